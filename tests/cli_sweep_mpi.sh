#!/usr/bin/env bash
# gearpi sweep under MPI (docs/SWEEP.md): `mpirun -n 2 --oversubscribe gearpi sweep` on a tiny
# sweep (C3b on 25 x 18 cells, five values of Omega, 10 periods stepped) gives exactly the
# single-process result: the records (printed with %.17g, so bit for bit) and the
# deterministic branches are identical; both ranks computed points (the work queue hands
# them out dynamically); every point was computed once. With five processes rank 0 only
# serves (and, with --write-every 1000, writes the file once at the end): the same records,
# none computed by rank 0. Skipped (77) when mpirun is
# missing or gearpi was built without MPI.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
if ! command -v mpirun >/dev/null 2>&1; then
  echo "cli_sweep_mpi: skipped: no mpirun on PATH (Debian: openmpi-bin)"
  exit 77
fi
if ! "$GEARPI" sweep --help | grep -q "this build: MPI enabled"; then
  echo "cli_sweep_mpi: skipped: gearpi was built without MPI (cmake -DGP_MPI=ON needs libopenmpi-dev)"
  exit 77
fi
tmp=$(mktemp -d "$GP_BUILD_DIR/cli_sweep_mpi.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fails=0
checks=0
ok() { checks=$((checks + 1)); }
bad() { checks=$((checks + 1)); fails=$((fails + 1)); echo "FAIL: $*" >&2; }
check() { local what=$1; shift; if "$@"; then ok; else bad "$what"; fi; }
if [ "$(id -u)" -eq 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMPI_MCA_rmaps_base_oversubscribe=1
# Under AddressSanitizer (make check-asan) LeakSanitizer reports what OpenMPI itself keeps
# after MPI_Finalize (libmpi and its dlopen'ed components, about 20 kB per process): not ours,
# and not suppressible by library name for the unloaded components. Leak checking of the
# sweep's own code is done by cli_sweep (one process, the same code but the transport).
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
CASE="$GP_SOURCE_DIR/examples/c3b.ini"
ARGS=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set time.end=10T
      --set time.output=10T --set sweep.param=model.omega --set sweep.values=0.65:0.85:0.05
      --set sweep.method=stepping --set sweep.search=8,6 --set sweep.transient=60
      --set sweep.max_periods=200 --threads 1 -q)

"$GEARPI" sweep "$CASE" -o "$tmp/one.h5" "${ARGS[@]}" 2>"$tmp/one.err"
check "single process exits 0 ($(cat "$tmp/one.err"))" [ $? -eq 0 ]
mpirun -n 2 --oversubscribe "$GEARPI" sweep "$CASE" -o "$tmp/two.h5" "${ARGS[@]}" \
  >"$tmp/two.out" 2>"$tmp/two.err"
st=$?
check "mpirun -n 2 exits 0 (got $st: $(tail -3 "$tmp/two.err"))" [ $st -eq 0 ]

"$GEARPI" sweep --table "$tmp/one.h5" --no-cost > "$tmp/one.csv"
"$GEARPI" sweep --table "$tmp/two.h5" --no-cost > "$tmp/two.csv"
check "records of 2 processes equal those of 1, bit for bit" cmp -s "$tmp/one.csv" "$tmp/two.csv"
check "5 points" [ "$(tail -n +2 "$tmp/two.csv" | wc -l)" -eq 5 ]
"$GEARPI" sweep --branches "$tmp/one.h5" > "$tmp/one-br.csv"
"$GEARPI" sweep --branches "$tmp/two.h5" > "$tmp/two-br.csv"
check "branches of 2 processes equal those of 1" cmp -s "$tmp/one-br.csv" "$tmp/two-br.csv"
check "branches not empty" [ "$(wc -l < "$tmp/two-br.csv")" -gt 5 ]

"$GEARPI" sweep --table "$tmp/two.h5" > "$tmp/two-full.csv"
rank_col=$(head -1 "$tmp/two-full.csv" | tr ',' '\n' | grep -nx rank | cut -d: -f1)
eval_col=$(head -1 "$tmp/two-full.csv" | tr ',' '\n' | grep -nx evaluations | cut -d: -f1)
ranks=$(tail -n +2 "$tmp/two-full.csv" | cut -d, -f"$rank_col" | sort -u | tr '\n' ' ')
check "both ranks computed points (ranks: $ranks)" [ "$ranks" = "0 1 " ]
check "every point computed once" \
  [ -z "$(tail -n +2 "$tmp/two-full.csv" | cut -d, -f"$eval_col" | grep -vx 1)" ]

# five processes: rank 0 only hands out and writes (more than 4), four workers compute
mpirun -n 5 --oversubscribe "$GEARPI" sweep "$CASE" -o "$tmp/five.h5" "${ARGS[@]}" \
  --write-every 1000 >"$tmp/five.out" 2>"$tmp/five.err"
st=$?
check "mpirun -n 5 exits 0 (got $st: $(tail -3 "$tmp/five.err"))" [ $st -eq 0 ]
"$GEARPI" sweep --table "$tmp/five.h5" --no-cost > "$tmp/five.csv"
check "records of 5 processes (rank 0 serving only, one write at the end) equal those of 1" \
  cmp -s "$tmp/one.csv" "$tmp/five.csv"
"$GEARPI" sweep --table "$tmp/five.h5" > "$tmp/five-full.csv"
ranks=$(tail -n +2 "$tmp/five-full.csv" | cut -d, -f"$rank_col" | sort -u | tr '\n' ' ')
check "rank 0 computed nothing with 5 processes (ranks: $ranks)" \
  [ -z "$(tail -n +2 "$tmp/five-full.csv" | cut -d, -f"$rank_col" | grep -x 0)" ]

echo "cli_sweep_mpi: $checks checks, $fails failed"
[ $fails -eq 0 ]
