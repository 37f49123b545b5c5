#!/usr/bin/env bash
# gearpi sweep under MPI (docs/SWEEP.md): `mpirun -n 2 --oversubscribe gearpi sweep` on a tiny
# sweep (C3b on 25 x 18 cells, five values of Omega, 10 periods stepped) gives exactly the
# single-process result: the records (printed with %.17g, so bit for bit) and the
# deterministic branches are identical; both ranks computed points (the work queue hands
# them out dynamically); every point was computed once. With five processes rank 0 only
# serves (and, with --write-every 1000, writes the file once at the end): the same records,
# none computed by rank 0. The steady-state method too (C3b over Omega = 0.7:0.9:0.05, the
# sweep that once differed between processes): ARPACK's start vectors are fixed, so that lambda2 of a point does not
# depend on the points its rank computed before. A point that fails on a worker is recorded
# (status and message) as it is by one process. Skipped (77) when mpirun is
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
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_sweep_mpi.XXXXXX"
tmp=$work
# check DESCRIPTION COMMAND...: counted in $checks and $fails like ok and bad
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

# the steady state (Anderson acceleration, its Ritz values by ARPACK) at five points: one
# process and two give the same records, lambda2 included
STEADY=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set sweep.param=model.omega
        --set sweep.values=0.7:0.9:0.05 --set sweep.search=8,6 --threads 1 -q)
"$GEARPI" sweep "$CASE" -o "$tmp/st1.h5" "${STEADY[@]}" 2>"$tmp/st1.err"
check "steady sweep, one process, exits 0 ($(cat "$tmp/st1.err"))" [ $? -eq 0 ]
mpirun -n 2 --oversubscribe "$GEARPI" sweep "$CASE" -o "$tmp/st2.h5" "${STEADY[@]}" \
  >"$tmp/st2.out" 2>"$tmp/st2.err"
st=$?
check "steady sweep, mpirun -n 2, exits 0 (got $st: $(tail -3 "$tmp/st2.err"))" [ $st -eq 0 ]
"$GEARPI" sweep --table "$tmp/st1.h5" --no-cost > "$tmp/st1.csv"
"$GEARPI" sweep --table "$tmp/st2.h5" --no-cost > "$tmp/st2.csv"
l2=$(head -1 "$tmp/st1.csv" | tr ',' '\n' | grep -nx lambda2 | cut -d: -f1)
check "steady sweep: lambda2 at every point (got $(tail -n +2 "$tmp/st1.csv" | cut -d, -f"$l2" | tr '\n' ' '))" \
  [ -z "$(tail -n +2 "$tmp/st1.csv" | cut -d, -f"$l2" | grep -v '^0\.')" ]
check "steady sweep: records of 2 processes equal those of 1, bit for bit ($(diff "$tmp/st1.csv" "$tmp/st2.csv" | wc -l) diff lines)" \
  cmp -s "$tmp/st1.csv" "$tmp/st2.csv"
"$GEARPI" sweep --table "$tmp/st2.h5" > "$tmp/st2-full.csv"
ranks=$(tail -n +2 "$tmp/st2-full.csv" | cut -d, -f"$rank_col" | sort -u | tr '\n' ' ')
check "steady sweep: both ranks computed points (ranks: $ranks)" [ "$ranks" = "0 1 " ]

# a failed point (C3b with D = r loses its probability on 25 x 18 cells at noise.D = 0.0004;
# cli_sweep.sh) computed by a worker: five processes, so that rank 0 computes nothing and
# the failure travels as a message; the file equals the single-process one
DCASE="$GP_SOURCE_DIR/examples/c3b-D.ini"
MIXED=(--set grid.x=-1.8,3.2,25 --set grid.v=-1.8,1.8,18 --set sweep.search=8,6
       --set sweep.param=noise.D --set sweep.values=0.0025,0.0004,0.003 --threads 1 -q)
"$GEARPI" sweep "$DCASE" -o "$tmp/f1.h5" "${MIXED[@]}" 2>"$tmp/f1.err"
check "a failed point, one process: exit 1 (got $?)" [ $? -eq 1 ]
mpirun -n 5 --oversubscribe "$GEARPI" sweep "$DCASE" -o "$tmp/f5.h5" "${MIXED[@]}" \
  >"$tmp/f5.out" 2>"$tmp/f5.err"
st=$?
check "a failed point, mpirun -n 5: exit 1 (got $st: $(tail -3 "$tmp/f5.err"))" [ $st -eq 1 ]
check "a failed point, mpirun -n 5: the summary line" \
  grep -q "^gearpi sweep: 1 of 3 points failed (the first: point 1" "$tmp/f5.err"
"$GEARPI" sweep --table "$tmp/f1.h5" --no-cost > "$tmp/f1.csv"
"$GEARPI" sweep --table "$tmp/f5.h5" --no-cost > "$tmp/f5.csv"
check "a failed point: status column ok failed ok" \
  [ "$(tail -n +2 "$tmp/f5.csv" | cut -d, -f4 | tr '\n' ' ')" = "ok failed ok " ]
check "a failed point: the table of 5 processes (status and message too) equals that of 1" \
  cmp -s "$tmp/f1.csv" "$tmp/f5.csv"

echo "cli_sweep_mpi: $checks checks, $fails failed"
[ $fails -eq 0 ]
