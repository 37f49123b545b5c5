#!/usr/bin/env bash
# The installed library as a user meets it: `cmake --install` of this build into a staging
# prefix ($GP_BUILD_DIR/stage), then examples/c-api/moments.c compiled against the staged
# headers and linked with the staged shared library through `pkg-config --cflags --libs
# gearpi` alone, run on a case, and its moments compared with the program's
# (the installed `gearpi pi` + `gearpi export --what moments`: the same numbers to the
# last digit).
# Also: what the install holds (headers, both libraries with the shared one's SONAME,
# gearpi.pc with the staging prefix, the program, one manual page per command that
# `man -l` reads), the static link through `pkg-config --static`, and every public
# header compiled as C++ (extern "C"); the Python package installed, and built by pip.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_install.XXXXXX"
tmp=$work
CC=${CC:-cc}
command -v "$CC" >/dev/null || { echo "no C compiler: skipped"; exit 77; }

# the sanitizer builds make no products (CMakeLists.txt): the optimised build runs this test
if grep -qE '^GP_(SANITIZE|FUZZ):BOOL=ON' "$GP_BUILD_DIR/CMakeCache.txt" 2>/dev/null; then
  echo "sanitizer build: skipped"
  exit 77
fi

stage=$GP_BUILD_DIR/stage
rm -rf "$stage"
cmake --install "$GP_BUILD_DIR" --prefix "$stage" >"$tmp/install.log" 2>&1 ||
  { cat "$tmp/install.log"; bad "cmake --install failed"; exit 1; }
pc=$(find "$stage" -name gearpi.pc | head -1)
[ -n "$pc" ] && ok || { bad "no gearpi.pc installed"; exit 1; }
libdir=$(dirname "$(dirname "$pc")")
export PKG_CONFIG_PATH=$(dirname "$pc")

# what is installed
expect "$("$stage/bin/gearpi" --version 2>&1)" "$("$GEARPI" --version)" "installed bin/gearpi runs"
[ -f "$libdir/libgearpi.a" ] && ok || bad "libgearpi.a"
soname=$(objdump -p "$libdir/libgearpi.so" 2>/dev/null | awk '$1 == "SONAME" { print $2 }')
case $soname in libgearpi.so.[0-9]*) ok ;; *) bad "libgearpi.so: SONAME '$soname'" ;; esac
[ -e "$libdir/$soname" ] && ok || bad "$soname is not installed"
for h in "$GP_SOURCE_DIR"/include/gearpi/*.h; do
  cmp -s "$h" "$stage/include/gearpi/${h##*/}" || bad "header ${h##*/} not installed"
done
[ -f "$stage/include/gearpi/gearpi.h" ] && ok || bad "gearpi/gearpi.h"
expect "$(pkg-config --variable=prefix gearpi)" "$stage" "gearpi.pc prefix"
expect "$(pkg-config --modversion gearpi)" "$("$GEARPI" --version | cut -d' ' -f2)" "gearpi.pc version"

# a manual page per command of `gearpi --help`, each readable with man -l
commands=$("$GEARPI" --help | awk '/^commands:/ { on = 1; next } on && /^$/ { exit } on { print $1 }')
[ -n "$commands" ] && ok || bad "no commands in gearpi --help"
if command -v man >/dev/null; then
  for c in "" $commands; do
    page=$stage/share/man/man1/gearpi${c:+-$c}.1
    [ -f "$page" ] || { bad "no manual page $page"; continue; }
    # man -l formats it (troff's warnings about line adjustment are no error) and the page
    # holds the command's own --help text: the first words of its description
    text=$(MANWIDTH=80 man -l "$page" 2>"$tmp/man.err") || { bad "man -l $page: $(head -2 "$tmp/man.err")"; continue; }
    words=$("$GEARPI" $c --help 2>&1 | grep -m1 -vE '^ *(usage|$)' | awk '{ print $1, $2, $3 }')
    echo "$text" | tr -s ' \n' ' ' | grep -qF "$words" && ok || bad "man -l $page: no '$words'"
  done
fi

# the example against the installed library, shared
cflags=$(pkg-config --cflags gearpi) && libs=$(pkg-config --libs gearpi) && ok ||
  bad "pkg-config gearpi"
# shellcheck disable=SC2086
"$CC" -std=c11 -Wall -Wextra -Werror "$GP_SOURCE_DIR/examples/c-api/moments.c" -o "$tmp/moments" \
  $cflags $libs 2>"$tmp/cc.log" && ok || { cat "$tmp/cc.log"; bad "moments.c does not build"; exit 1; }
objdump -p "$tmp/moments" | grep -q "NEEDED *$soname" && ok || bad "moments not linked with $soname"

case=$GP_SOURCE_DIR/examples/c3a.ini
set_=(grid.x=-1.8,3.2,20 grid.v=-1.8,1.8,14 time.end=20T time.output=5T,10T,20T)
LD_LIBRARY_PATH=$libdir "$tmp/moments" "$case" "${set_[@]}" >"$tmp/api.csv" 2>"$tmp/api.err" &&
  ok || { cat "$tmp/api.err"; bad "moments failed"; }
# the library it ran on is the staged one
LD_LIBRARY_PATH=$libdir ldd "$tmp/moments" | grep -q "$libdir/$soname" && ok ||
  bad "moments does not load the staged $soname"
sets=()
for s in "${set_[@]}"; do sets+=(--set "$s"); done
"$stage/bin/gearpi" pi "$case" -o "$tmp/c3a.h5" "${sets[@]}" >/dev/null 2>&1 || bad "gearpi pi failed"
"$stage/bin/gearpi" export "$tmp/c3a.h5" --what moments >"$tmp/cli.csv" || bad "gearpi export failed"
expect "$(wc -l <"$tmp/api.csv")" "4" "moments rows (header and three outputs)"
cmp -s "$tmp/api.csv" "$tmp/cli.csv" && ok || { diff "$tmp/api.csv" "$tmp/cli.csv" | head >&2; bad "moments differ from gearpi export"; }

# the same through the static library
# shellcheck disable=SC2086
"$CC" -std=c11 "$GP_SOURCE_DIR/examples/c-api/moments.c" -o "$tmp/moments_static" $cflags \
  "$libdir/libgearpi.a" $(pkg-config --static --libs-only-other --libs-only-l gearpi | sed 's/-lgearpi//') \
  $(pkg-config --static --libs-only-L gearpi) 2>"$tmp/cc.log" && ok || { cat "$tmp/cc.log"; bad "static link"; }
if [ -x "$tmp/moments_static" ]; then
  objdump -p "$tmp/moments_static" | grep -q "NEEDED *libgearpi" && bad "static build needs libgearpi.so" || ok
  "$tmp/moments_static" "$case" "${set_[@]}" | cmp -s - "$tmp/cli.csv" && ok || bad "static moments differ"
fi

# every public header as C++: extern "C" and nothing C-only in the declarations
if command -v c++ >/dev/null; then
  printf '#include "gearpi/gearpi.h"\nint main() { return gp_status_string(GP_OK) == 0; }\n' >"$tmp/t.cc"
  # shellcheck disable=SC2086
  c++ -Wall -Werror "$tmp/t.cc" -o "$tmp/t_cxx" $cflags $libs 2>"$tmp/cxx.log" && ok ||
    { head -20 "$tmp/cxx.log" >&2; bad "the public headers do not compile and link as C++"; }
fi

# the Python package (when the build made it: python3-dev and numpy present): installed
# into the staged site directory, it imports without LD_LIBRARY_PATH (its RPATH finds the
# staged libgearpi.so) and gives the program's moments; and `pip install
# --no-build-isolation` builds it against the staged library through pkg-config, offline
py=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$GP_BUILD_DIR/CMakeCache.txt")
if ls "$GP_BUILD_DIR"/python/gearpi/_gearpi*.so >/dev/null 2>&1 && [ -x "$py" ]; then
  site=$(dirname "$(dirname "$(find "$stage" -name '_gearpi*.so' | head -1)")")
  [ -f "$site/gearpi/__init__.py" ] && ok || bad "the Python package is not installed"
  loaded=$(ldd "$site"/gearpi/_gearpi*.so | awk '$1 ~ /^libgearpi/ { print $3 }')
  [ -n "$loaded" ] && [ "$(readlink -f "$loaded")" = "$(readlink -f "$libdir/$soname")" ] && ok ||
    bad "the installed extension loads '$loaded', not the staged $soname"
  check_py() { # PYTHONPATH: the moments of the staged package equal the program's
    PYTHONPATH=$1 "$py" -c "
import sys, numpy as np, gearpi
assert gearpi.__file__.startswith(sys.argv[1]), gearpi.__file__
r = gearpi.pi(gearpi.Case(sys.argv[2], set=sys.argv[4:]), progress=False)
cli = gearpi.load(sys.argv[3])
assert np.array_equal(r.moments['mean_x'], cli.moments['mean_x'])
assert np.array_equal(r.joint()[2], cli.joint()[2])
" "$1" "$case" "$tmp/c3a.h5" "${set_[@]}" 2>"$tmp/py.err" && ok ||
      { head -5 "$tmp/py.err" >&2; bad "$2: the package's numbers differ or it fails"; }
  }
  check_py "$site" "cmake --install"
  if "$py" -c "import pip, setuptools" 2>/dev/null; then
    cp -r "$GP_SOURCE_DIR/python" "$tmp/pysrc" # pip builds in the tree: a copy
    PIP_NO_INDEX=1 "$py" -m pip install --no-build-isolation --no-deps --target "$tmp/pip" \
      "$tmp/pysrc" >"$tmp/pip.log" 2>&1 && ok || { tail -5 "$tmp/pip.log" >&2; bad "pip install"; }
    check_py "$tmp/pip" "pip install"
  fi
else
  echo "the Python package was not built: its checks skipped"
fi

echo "cli_install: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
