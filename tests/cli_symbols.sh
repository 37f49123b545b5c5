#!/usr/bin/env bash
# The shared library exports the public API and nothing else: the symbols that
# `nm -D --defined-only libgearpi.so` lists are exactly the functions declared in the
# public headers include/gearpi/*.h (as the compiler reads them: gcc -aux-info on
# gearpi/gearpi.h, static inline ones left out) and the objects declared extern there,
# each a gp_ name; no function of src/ that
# is not declared there is exported (the library is compiled with -fvisibility=hidden,
# include/gearpi/export.h).
set -u
: "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_symbols.XXXXXX"
tmp=$work
CC=${CC:-cc}
# the sanitizer builds make no products (CMakeLists.txt): the optimised build runs this test
if grep -qE '^GP_(SANITIZE|FUZZ):BOOL=ON' "$GP_BUILD_DIR/CMakeCache.txt" 2>/dev/null; then
  echo "sanitizer build: skipped"
  exit 77
fi
lib=$GP_BUILD_DIR/libgearpi.so
[ -f "$lib" ] || { echo "FAIL: no $lib"; exit 1; }
command -v nm >/dev/null || { echo "no nm: skipped"; exit 77; }

# exported: defined dynamic symbols, without the linker's own (_init, _fini)
nm -D --defined-only "$lib" | awk 'NF == 3 { print $3 }' | sed 's/@.*//' |
  grep -vxE '_init|_fini' | sort -u >"$tmp/exported"
# declared: the prototypes that the public headers give the compiler
"$CC" -std=c11 -c -x c "$GP_BUILD_DIR/include/gearpi/gearpi.h" -o "$tmp/h.o" \
  -I"$GP_SOURCE_DIR/include" -I"$GP_BUILD_DIR/include" -aux-info "$tmp/aux" 2>"$tmp/cc.log" ||
  { cat "$tmp/cc.log"; echo "FAIL: the public headers do not compile"; exit 1; }
grep -F "$GP_SOURCE_DIR/include/gearpi/" "$tmp/aux" | grep -v '\*/ static ' |
  sed -E 's/^\/\*[^*]*\*\/ *//; s/ *\(.*//; s/.*[ *]//' >"$tmp/declared.fn"
# ... and the objects they declare extern (tables of names)
"$CC" -std=c11 -E -x c "$GP_BUILD_DIR/include/gearpi/gearpi.h" -I"$GP_SOURCE_DIR/include" |
  awk -v dir="$GP_SOURCE_DIR/include/gearpi/" '/^# [0-9]+ "/ { mine = index($3, dir) == 2; next }
    mine' | grep -E '^extern [^(]*;' | sed -E 's/ *(\[.*)?;.*//; s/.*[ *]//' >"$tmp/declared.obj"
sort -u "$tmp/declared.fn" "$tmp/declared.obj" >"$tmp/declared"

n_exp=$(wc -l <"$tmp/exported")
n_dec=$(wc -l <"$tmp/declared")
[ "$n_dec" -gt 50 ] && ok || bad "only $n_dec declarations read from the public headers"
[ "$n_exp" -gt 50 ] && ok || bad "only $n_exp exported symbols"

not_gp=$(grep -v '^gp_' "$tmp/exported")
[ -z "$not_gp" ] && ok || bad "exported without the gp_ prefix: $(echo $not_gp)"
extra=$(comm -23 "$tmp/exported" "$tmp/declared")
[ -z "$extra" ] && ok || bad "exported but not declared in include/gearpi/: $(echo $extra)"
missing=$(comm -13 "$tmp/exported" "$tmp/declared")
[ -z "$missing" ] && ok || bad "declared in include/gearpi/ but not exported (or not defined): $(echo $missing)"

# the test itself: hidden functions exist, so that the comparison means something
nm --defined-only "$lib" | awk '$2 == "t" { print $3 }' | grep -q '^gp_' && ok ||
  bad "no hidden gp_ function in the library's full symbol table (is it stripped?)"

echo "cli_symbols: $n_exp exported, $n_dec declared; $checks checks, $fails failed"
[ "$fails" -eq 0 ]
