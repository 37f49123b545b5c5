#!/usr/bin/env bash
# The `make bench` driver: runs every built benchmark BUILD_DIR/bench_* (the programs of
# bench/bench_*.c, each printing markdown) and collects their output, under a header with
# the date, the machine, the load and the commit, into bench/results.md (replaced on
# success). bench_mc gets the numpy Euler row (bench/numpy_euler.py, with Debian's
# python3-numpy: `bash scripts/deps.sh`; skipped, and said so, without it);
# bench_accuracy reads the cached Monte Carlo reference in out/bench/mcref.
#
# usage: bash bench/run.sh BUILD_DIR              all benchmarks -> bench/results.md
#        bash bench/run.sh --reference BUILD_DIR [K]
#            the Monte Carlo reference of bench_accuracy: K (default 10) runs of
#            `gearpi mc examples/c3a.ini` with 1e6 samples, seeds 1..K, to 40T, into
#            out/bench/mcref/c3a_seed<k>.h5 (runs already there are kept; 130 s of
#            CPU each: about a minute on 2 free cores)
# OpenMP threads wait passively (OMP_WAIT_POLICY=passive unless set): on a shared machine,
# whose load changes during a run, spinning threads that wait for a preempted one cost two
# to three times the run; on a free machine spinning is 10-20% faster (docs/PERFORMANCE.md).
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}

if [ "${1:-}" = "--reference" ]; then
  build=${2:?usage: bash bench/run.sh --reference BUILD_DIR [K]}
  k_max=${3:-10}
  dir="$root/out/bench/mcref"
  mkdir -p "$dir"
  for k in $(seq 1 "$k_max"); do
    f="$dir/c3a_seed$k.h5"
    [ -e "$f" ] && continue
    echo "bench/run.sh: Monte Carlo reference, seed $k of $k_max" >&2
    "$build/gearpi" mc "$root/examples/c3a.ini" -o "$f" --set mc.samples=1000000 \
      --set mc.seed="$k" --set time.output=40T -q || exit 1
  done
  echo "bench/run.sh: reference in $dir" >&2
  exit 0
fi

build=${1:?usage: bash bench/run.sh BUILD_DIR}
out="$here/results.md"
tmp=$(mktemp "$here/results.md.XXXXXX")
trap 'rm -f "$tmp"' EXIT

benches=()
for src in "$here"/bench_*.c; do
  [ -e "$src" ] || continue
  name=$(basename "$src" .c)
  if [ -x "$build/$name" ]; then
    benches+=("$build/$name")
  else
    echo "bench/run.sh: $name is not built in $build (make bench builds it)" >&2
  fi
done
if [ ${#benches[@]} -eq 0 ]; then
  echo "bench/run.sh: no benchmark built in $build" >&2
  exit 1
fi

start=$(date +%s)
{
  echo "# Benchmarks"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -n), $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //'),"
  echo "$(nproc 2>/dev/null || echo '?') cores, load average $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null) at the start,"
  echo "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown), OMP_WAIT_POLICY=$OMP_WAIT_POLICY."
  echo "Wall times: a loaded machine gives lower speeds; the CPU-time columns show what the"
  echo "code does per core. Summary and analysis: docs/PERFORMANCE.md."
  echo
} >"$tmp"

# numpy Euler (bench_mc's comparison row), measured here, just before bench_mc
numpy_args=()
if /usr/bin/python3 -c 'import numpy' 2>/dev/null; then
  echo "bench/run.sh: running numpy_euler.py" >&2
  line=$(/usr/bin/python3 "$here/numpy_euler.py" 100000 5000)
  set -- $line
  if [ "${1:-}" = numpy_euler ] && [ $# -eq 7 ]; then
    numpy_args=(--numpy "$2,$3,$4,$5")
  else
    echo "bench/run.sh: numpy_euler.py failed" >&2
  fi
else
  numpy_note="(python3-numpy is not installed: the numpy Euler row is skipped; bash scripts/deps.sh installs it)"
fi

status=0
for b in "${benches[@]}"; do
  name=$(basename "$b")
  args=()
  case "$name" in
    bench_mc) args=("${numpy_args[@]}") ;;
    bench_accuracy) args=("$root/out/bench/mcref") ;;
  esac
  echo "bench/run.sh: running $name" >&2
  if "$b" "${args[@]}" >>"$tmp"; then
    echo >>"$tmp"
  else
    echo "bench/run.sh: $name failed" >&2
    echo "($name failed)" >>"$tmp"
    echo >>"$tmp"
    status=1
  fi
  if [ "$name" = bench_mc ] && [ -n "${numpy_note:-}" ]; then
    echo "$numpy_note" >>"$tmp"
    echo >>"$tmp"
  fi
done
echo "All benchmarks: $(( $(date +%s) - start )) s; load average $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null) at the end." >>"$tmp"
mv "$tmp" "$out"
trap - EXIT
echo "bench/run.sh: wrote $out" >&2
exit $status
