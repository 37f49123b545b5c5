#!/usr/bin/env bash
# The key reference of docs/CASEFILE.md is the program's key table: the lines between its
# markers are exactly `gearpi case --keys --markdown` (scripts/casefile_keys.sh --check);
# and the listing covers every key the reader knows (an unknown key is refused, a listed
# key of the model is accepted by the reader).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_casefile_keys.XXXXXX"

check "the reference in docs/CASEFILE.md is current" \
    bash "$GP_SOURCE_DIR/scripts/casefile_keys.sh" "$GEARPI" --check

# a stale copy is caught: the check fails on a document whose reference lost a row
mkdir -p "$work/repo/docs" "$work/repo/scripts"
cp "$GP_SOURCE_DIR/scripts/casefile_keys.sh" "$work/repo/scripts/"
grep -v '^| `truncation` |' "$GP_SOURCE_DIR/docs/CASEFILE.md" >"$work/repo/docs/CASEFILE.md"
check "a stale reference fails the check" \
    bash -c '! bash "$1" "$2" --check >/dev/null 2>&1' _ "$work/repo/scripts/casefile_keys.sh" "$GEARPI"

# every [pi] key listed is one the reader takes: the listing and the reader agree
keys=$("$GEARPI" case --keys | grep -E '^pi\.' | sed 's/^pi\.//')
check "--keys lists the [pi] keys" test "$(echo "$keys" | wc -l)" -ge 10
for k in $keys; do
    "$GEARPI" convert "$GP_SOURCE_DIR/examples/c3a.ini" --set "pi.$k=nonsense" 2>"$work/err" >/dev/null
    grep -q "unknown key" "$work/err" && bad "pi.$k is listed but the reader does not know it" || ok
done
"$GEARPI" convert "$GP_SOURCE_DIR/examples/c3a.ini" --set pi.no_such_key=1 2>"$work/err" >/dev/null
grep -q "pi.no_such_key: unknown key" "$work/err" && ok || bad "an unlisted key is not refused"

[ "$fail" = 0 ] && [ "$fails" = 0 ] && echo "cli_casefile_keys: $checks checks passed" && exit 0
exit 1
