#!/usr/bin/env bash
# The program given garbage (docs/ROBUSTNESS.md): a binary file, an empty file, a case
# with a 10 MB line, a file over 16 MiB, a directory, a missing file, a result file
# given as a case; and as a result: truncated, empty, text, a directory, a missing file,
# inputs found by fuzzing. Every command that reads the input must exit nonzero with one
# line on stderr, "gearpi CMD: " + the file name + what is wrong, print nothing on
# stdout and write no output file (an existing output file stays as it was).
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}" "${GP_BUILD_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch "$GP_BUILD_DIR/cli_robust.XXXXXX"
tmp=$work
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# Under AddressSanitizer (make check-asan) an allocation that cannot be served aborts; a
# damaged result can make libhdf5 ask for exabytes, which without ASan simply fails and is
# reported. Let ASan behave the same way (options given by the caller come after, and win).
export ASAN_OPTIONS="allocator_may_return_null=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"

# Nothing in $tmp/out but the sentinel file.
out_clean() {
    [ "$(ls -A "$tmp/out")" = "existing.h5" ] && cmp -s "$tmp/out/existing.h5" "$tmp/sentinel"
}

# expect_refusal NAME LINES TEXT -- COMMAND...: nonzero exit, nothing on stdout, stderr
# of LINES lines whose first line starts with "gearpi CMD: " and contains TEXT, and no new
# file in $tmp/out. LINES = 0: any number of lines, one of them gearpi's message.
expect_refusal() {
    local name=$1 lines=$2 text=$3
    shift 4
    local cmd=$2
    checks=$((checks + 1))
    rm -rf "$tmp/out"
    mkdir -p "$tmp/out"
    cp "$tmp/sentinel" "$tmp/out/existing.h5"
    if "$@" >"$tmp/stdout" 2>"$tmp/stderr"; then
        fail "$name: exit status 0"
        return
    fi
    local first
    first=$(head -1 "$tmp/stderr")
    [ "$lines" -eq 0 ] && first=$(grep -m1 "^gearpi $cmd: " "$tmp/stderr")
    case $first in
    "gearpi $cmd: "*) ;;
    *) fail "$name: message does not start with 'gearpi $cmd: ': $first"; return ;;
    esac
    grep -qF -- "$text" <<<"$first" || { fail "$name: no '$text' in: $first"; return; }
    if [ "$lines" -gt 0 ] && [ "$(wc -l <"$tmp/stderr")" -ne "$lines" ]; then
        fail "$name: $(wc -l <"$tmp/stderr") lines on stderr: $(cat "$tmp/stderr")"
        return
    fi
    [ -s "$tmp/stdout" ] && { fail "$name: wrote to stdout: $(head -c 200 "$tmp/stdout")"; return; }
    out_clean || fail "$name: output directory changed: $(ls -A "$tmp/out")"
}

printf 'not a result: an output that must stay as it is\n' >"$tmp/sentinel"

# --- bad case files ------------------------------------------------------------------
bad="$tmp/bad"
mkdir -p "$bad"
awk 'BEGIN { for (k = 0; k < 12; k++) for (i = 1; i < 256; i++) printf "%c", i }' \
    </dev/null >"$bad/bytes.ini"                     # every byte but NUL; line 1 = \001..\011
{ cat "$bad/bytes.ini"; head -c 16 /dev/zero; cat "$bad/bytes.ini"; } >"$bad/binary.ini" # with NULs
: >"$bad/empty.ini"
{ printf '[model]\ntype = smooth\nzeta = 0.'; head -c $((10 * 1024 * 1024)) /dev/zero | tr '\0' 5
  printf '\n'; } >"$bad/longline.ini"                # a 10 MB line 3
{ head -c $((17 * 1024 * 1024)) /dev/zero | tr '\0' '\n'; } >"$bad/huge.ini"
mkdir -p "$bad/directory.ini"
"$GP_BUILD_DIR/test_h5_sample" --write "$tmp/good.h5" --method pi --mean-x 0.3 >/dev/null ||
    { echo "cannot write a sample result" >&2; exit 1; }
cp "$tmp/good.h5" "$bad/result.ini"

case_inputs=(
    "binary.ini|contains a NUL byte"
    "bytes.ini|:1: syntax error"
    "empty.ini|model.type: missing"
    "longline.ini|:3: line too long"
    "huge.ini|larger than 16 MiB"
    "directory.ini|cannot read: Is a directory"
    "missing.ini|cannot open: No such file"
    "result.ini|contains a NUL byte"
)
for item in "${case_inputs[@]}"; do
    f=$bad/${item%%|*}
    text=${item#*|}
    n=$(basename "$f")
    case $text in
    :*) want="$f$text" ;;   # file:line: message
    *) want="$f: $text" ;;
    esac
    expect_refusal "convert $n" 1 "$want" -- "$GEARPI" convert "$f" -o "$tmp/out/case.ini"
    expect_refusal "convert $n (existing -o)" 1 "$f" -- "$GEARPI" convert "$f" -o "$tmp/out/existing.h5"
    expect_refusal "fit $n" 1 "$f" -- "$GEARPI" fit "$f"
    expect_refusal "pi $n" 1 "$f" -- "$GEARPI" pi "$f" -o "$tmp/out/r.h5"
    expect_refusal "pi $n (existing -o)" 1 "$f" -- "$GEARPI" pi "$f" -o "$tmp/out/existing.h5"
    expect_refusal "det $n" 1 "$f" -- "$GEARPI" det "$f" -o "$tmp/out/det"
    expect_refusal "basin $n" 1 "$f" -- "$GEARPI" basin "$f" -o "$tmp/out/basin"
    expect_refusal "mc $n" 1 "$f" -- "$GEARPI" mc "$f" -o "$tmp/out/r.h5"
done
# the file:line form for the line errors (the case reader names the line)
expect_refusal "line of the long line" 1 "$bad/longline.ini:3: line too long" -- \
    "$GEARPI" convert "$bad/longline.ini"

# --- bad result files ----------------------------------------------------------------
size=$(wc -c <"$tmp/good.h5")
head -c $((size / 2)) "$tmp/good.h5" >"$bad/half.h5"
head -c 4 "$tmp/good.h5" >"$bad/four-bytes.h5"
: >"$bad/empty.h5"
cp "$GP_SOURCE_DIR/examples/c2.ini" "$bad/text.h5"
mkdir -p "$bad/directory.h5"
cp "$GP_SOURCE_DIR/tests/data/fuzz/h5-float-element-size.h5" "$bad/float-size.h5"
cp "$GP_SOURCE_DIR/tests/data/fuzz/h5-dataset-header.h5" "$bad/header.h5"
result_inputs=(
    "half.h5|truncated file"
    "four-bytes.h5|not an HDF5 file"
    "empty.h5|not an HDF5 file"
    "text.h5|not an HDF5 file"
    "directory.h5|not an HDF5 file"
    "missing.h5|No such file"
    "float-size.h5|has floating-point elements of"
    "header.h5|cannot open dataset /grid/v"
)
for item in "${result_inputs[@]}"; do
    f=$bad/${item%%|*}
    text=${item#*|}
    n=$(basename "$f")
    expect_refusal "export $n" 1 "cannot read '$f': " -- "$GEARPI" export "$f" --what moments
    expect_refusal "export $n text" 1 "$text" -- "$GEARPI" export "$f" --what joint --time 40T
    expect_refusal "compare good $n" 1 "cannot read '$f': " -- "$GEARPI" compare "$tmp/good.h5" "$f"
    expect_refusal "compare $n good" 1 "$text" -- "$GEARPI" compare "$f" "$tmp/good.h5" --csv
done
# A file whose metadata claims an impossible size (found by fuzzing): refused with
# gearpi's message; libhdf5 1.10 then prints its own "infinite loop closing library" at
# exit (docs/ROBUSTNESS.md, known limitations; under ASan also a warning about the failed
# allocation and libhdf5's leak), so only gearpi's line is checked here.
huge="$GP_SOURCE_DIR/tests/data/fuzz/h5-huge-metadata.h5"
expect_refusal "export huge metadata" 0 "cannot read '$huge': cannot open the file" -- \
    "$GEARPI" export "$huge" --what moments

# the good result is accepted by the same commands (the refusals above are about input)
checks=$((checks + 1))
"$GEARPI" export "$tmp/good.h5" --what moments >/dev/null 2>&1 || fail "export of the good result"
checks=$((checks + 1))
"$GEARPI" compare "$tmp/good.h5" "$tmp/good.h5" --csv >/dev/null 2>&1 || fail "compare of the good result"

echo "cli_robust: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
