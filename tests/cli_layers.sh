#!/usr/bin/env bash
# No #include and no call points up a layer of the library (scripts/check_layers.sh: the
# layers and their order; the calls from the build's object files), and the check itself
# finds a violation when there is one: a copy of the tree with a numerics file that
# includes an I/O header, or one of a peer layer, must fail it, naming file:line; an object
# of src/ode that calls the case reader (io) too, and so does an allow-listed call that is
# no longer made.
set -u
: "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_layers.XXXXXX"
tmp=$work
check="$GP_SOURCE_DIR/scripts/check_layers.sh"

objects=$GP_BUILD_DIR/layer_objects.txt
bash "$check" "$GP_SOURCE_DIR" "$objects" >"$tmp/out" 2>&1 && ok || bad "layer violations in the tree"
cat "$tmp/out"

# the check on a planted violation: src/ode including gearpi/h5.h (io)
mkdir -p "$tmp/tree"
cp -r "$GP_SOURCE_DIR/src" "$GP_SOURCE_DIR/include" "$tmp/tree/"
cp -r "$GP_SOURCE_DIR/scripts" "$tmp/tree/"
f=$(ls "$tmp/tree"/src/ode/*.c | head -1)
printf '#include "gearpi/h5.h"\n' >>"$f"
n=$(wc -l <"$f")
bash "$tmp/tree/scripts/check_layers.sh" "$tmp/tree" >"$tmp/planted" 2>&1 && bad "planted violation passed"
grep -q "src/ode/${f##*/}:$n: .*gearpi/h5.h.*io" "$tmp/planted" && ok ||
  { cat "$tmp/planted"; bad "planted violation not reported as file:line"; }
# a peer include (mc -> pi) is a violation too
f=$(ls "$tmp/tree"/src/mc/*.c | head -1)
cp "$GP_SOURCE_DIR"/src/ode/*.c "$tmp/tree/src/ode/"
printf '#include "pi/operator.h"\n' >>"$f"
bash "$tmp/tree/scripts/check_layers.sh" "$tmp/tree" >"$tmp/peer" 2>&1 && bad "peer include passed"
grep -q "src/mc/${f##*/}:.*pi/operator.h.*peer" "$tmp/peer" && ok || { cat "$tmp/peer"; bad "peer include not reported"; }

# a planted call: an object of src/ode that calls gp_case_load (src/io)
obj=$tmp/obj/CMakeFiles/gp_numerics.dir/src/ode/planted.c.o
mkdir -p "$(dirname "$obj")"
printf 'int gp_case_load(void);\nint gp_planted(void) { return gp_case_load(); }\n' |
  "${CC:-cc}" -x c -c - -o "$obj" || bad "cannot compile the planted object"
{ cat "$objects"; echo "$obj"; } >"$tmp/objects"
bash "$check" "$GP_SOURCE_DIR" "$tmp/objects" >"$tmp/call" 2>&1 && bad "planted call passed"
grep -q "call violation: src/ode/planted.c: calls gp_case_load .*io" "$tmp/call" && ok ||
  { cat "$tmp/call"; bad "planted call not reported"; }
# an allow-listed call that is no longer made fails the check (a copy of the check with
# one planted entry), so that the allow-list stays current
sed 's/^KNOWN_CALLS=(/KNOWN_CALLS=(\n  sweep:gp_no_such_call/' "$check" >"$tmp/check_stale.sh"
grep -q 'gp_no_such_call' "$tmp/check_stale.sh" || bad "cannot plant the allow-list entry"
if bash "$tmp/check_stale.sh" "$GP_SOURCE_DIR" "$objects" >"$tmp/gone" 2>&1; then
  bad "stale allow-list entry passed"
else
  grep -q "is gone" "$tmp/gone" && ok || { cat "$tmp/gone"; bad "stale allow-list not reported"; }
fi

echo "cli_layers: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
