#!/usr/bin/env bash
# Install the Debian packages gearpi needs to build, test and plot.
# Idempotent and non-interactive: packages already present are skipped.
# usage: bash scripts/deps.sh   (the C library and program never need Python; the Python
# package, python/, is built when python3-dev and python3-numpy are there; its figures
# want python3-matplotlib, not installed here)
set -euo pipefail

packages=(
  build-essential cmake pkg-config   # toolchain
  libinih-dev                        # case files (INI)
  libhdf5-dev                        # results
  librandom123-dev                   # counter-based random numbers (Philox)
  libomp-dev clang                   # OpenMP runtime for clang, libFuzzer, sanitizers
  gnuplot-nox                        # figures
  zlib1g-dev                         # PNG decoding in the figure tests (tests/png_check.c)
  valgrind                           # make check-valgrind
  libarpack2-dev                     # Arnoldi (ARPACK) for the periodic steady state
  libopenmpi-dev openmpi-bin         # MPI sweeps (optional at configure time)
  help2man man-db                    # manual pages from --help; man -l reads them in check
  python3-dev python3-numpy          # the Python package (python/); numpy: make bench too
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >/dev/null
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
