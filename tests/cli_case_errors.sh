#!/usr/bin/env bash
# `gearpi fit` and `gearpi convert` on good and bad case files: bad input exits nonzero
# with one message naming the file, the line (or the override) and the key; good input
# prints a case that reads back as the same case.
set -u
: "${GEARPI:?}" "${GP_SOURCE_DIR:?}"
. "$(dirname "$0")/shell_common.sh"
gp_scratch
tmp=$work

fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_error NAME EXPECTED-TEXT... -- COMMAND...: nonzero exit, stderr holds every text
expect_error() {
    local name=$1; shift
    local want=()
    while [ "$1" != "--" ]; do want+=("$1"); shift; done
    shift
    checks=$((checks + 1))
    if "$@" >"$tmp/out" 2>"$tmp/err"; then
        fail "$name: exit status 0"; return
    fi
    for w in "${want[@]}"; do
        grep -qF -- "$w" "$tmp/err" || { fail "$name: no '$w' in: $(cat "$tmp/err")"; return; }
    done
    [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$name: more than one line on stderr: $(cat "$tmp/err")"
}

base="$tmp/base.ini"
cat >"$base" <<'INI'
[model]
type = piecewise
alpha = 0.1
f0 = 0.4
f1 = 0.1
omega = 0.85
kappa1 = 1.2
kappa2 = 0.8
[noise]
S0 = 0.0009
[initial]
mean = 1.1, 0
var = 0.04, 0.04
[grid]
x = -1.8, 3.2, 50
v = -1.8, 1.8, 36
[time]
dt = T/12
end = 40T
INI

# bad_file NAME LINE KEY REPLACEMENT TEXT: replace line LINE of base by REPLACEMENT
bad_file() {
    local name=$1 line=$2 key=$3 repl=$4 text=$5
    sed "${line}s/.*/${repl}/" "$base" >"$tmp/$name.ini"
    expect_error "convert $name" "$tmp/$name.ini:$line: $key" "$text" -- \
        "$GEARPI" convert "$tmp/$name.ini"
}

bad_file unknown-key     3 model.alfa   "alfa = 0.1"           "unknown key"
# (inih reports no line for a section header: the message gives the line of its first key)
sed '9s/.*/[nois]/' "$base" >"$tmp/unknown-section.ini"
expect_error "convert unknown-section" "$tmp/unknown-section.ini:10: unknown section [nois]" -- \
    "$GEARPI" convert "$tmp/unknown-section.ini"
bad_file not-a-number    4 model.f0     "f0 = 0.4.1"           "not a number"
bad_file nan             5 model.f1     "f1 = nan"             "not a finite number"
bad_file inf             6 model.omega  "omega = inf"          "not a finite number"
bad_file damping         3 model.alpha  "alpha = -0.1"         "damping must be positive"
bad_file box             15 grid.x      "x = 3.2, -1.8, 50"    "must be below"
bad_file cells           16 grid.v      "v = -1.8, 1.8, 0"     "out of range"
bad_file step            18 time.dt     "dt = -T\/12"          "must be positive"
bad_file end             19 time.end    "end = -1"             "must be after start"
bad_file type            2 model.type   "type = gear"          "unknown model type"
bad_file syntax          7 ""           "kappa1 1.2"           "syntax error"

# missing key: names the file and the key
sed '/^kappa2/d' "$base" >"$tmp/missing.ini"
expect_error "missing" "$tmp/missing.ini: model.kappa2: missing" -- "$GEARPI" convert "$tmp/missing.ini"

# restitution, scheme, output time: through --set, the message names the override
sed 's/piecewise/rattle/; /^omega/d; /^kappa/d' "$base" >"$tmp/rattle.ini"
echo "restitution = 0.9" >>"$tmp/rattle.ini"
sed -i 's/^\[noise\]/restitution = 0.9\n[noise]/; $d' "$tmp/rattle.ini"
"$GEARPI" convert "$tmp/rattle.ini" >/dev/null || fail "rattle base does not load"
expect_error "restitution" "--set 'model.restitution=1.5'" "model.restitution" "(0, 1]" -- \
    "$GEARPI" convert "$tmp/rattle.ini" --set model.restitution=1.5
expect_error "scheme" "--set 'pi.scheme=spine'" "pi.scheme" "unknown scheme" -- \
    "$GEARPI" convert "$base" --set pi.scheme=spine
expect_error "output" "--set 'time.output=41T'" "time.output" "outside" -- \
    "$GEARPI" convert "$base" --set time.output=41T
expect_error "set syntax" "--set 'noise'" "section.key=value" -- \
    "$GEARPI" convert "$base" --set noise
expect_error "no file" "$tmp/none.ini" "cannot open" -- "$GEARPI" convert "$tmp/none.ini"

# fit: a case of another model, a bad [fit], bad options
expect_error "fit piecewise" "smooth" -- "$GEARPI" fit "$base"
sed 's/^type = piecewise/type = smooth/' "$base" >"$tmp/fit.ini"
expect_error "fit on bad case" "$tmp/fit.ini:3: model.alpha" "does not apply" -- \
    "$GEARPI" fit "$tmp/fit.ini"
expect_error "fit points" "--points" -- "$GEARPI" fit --points 2
expect_error "fit lo" "--lo" -- "$GEARPI" fit --lo x
expect_error "fit lo >= hi" "below" -- "$GEARPI" fit --lo 1 --hi 1

# good input: fit of C2's stated problem (docs/MODELS.md §2.1: about 0.903, 1.087, -0.209)
checks=$((checks + 1))
if out=$("$GEARPI" fit 2>&1); then
    a0=$(echo "$out" | sed -n 's/^a0 = //p')
    a3=$(echo "$out" | sed -n 's/^a3 = //p')
    awk -v a="$a0" -v b="$a3" 'BEGIN { exit !(a > 0.9025 && a < 0.9035 && b > -0.2095 && b < -0.2085) }' ||
        fail "fit: a0 = $a0, a3 = $a3"
else
    fail "fit: exit status nonzero: $out"
fi
# a [fit] section in a case is the problem fit solves: same numbers as the options
{ sed '/^a[013] *=/d' "$GP_SOURCE_DIR/examples/c2.ini"; printf '[fit]\nlo = -1\nhi = 1\ncontact = -0.5\npoints = 101\n'; } >"$tmp/c2fit.ini"
checks=$((checks + 1))
[ "$("$GEARPI" fit "$tmp/c2fit.ini" | grep '^a')" = "$("$GEARPI" fit --lo -1 --hi 1 --contact -0.5 --points 101 | grep '^a')" ] ||
    fail "fit of a [fit] section differs from the same options"
checks=$((checks + 1))
"$GEARPI" fit --help | grep -q "least squares" || fail "fit --help"
checks=$((checks + 1))
"$GEARPI" convert --help | grep -q "physical" || fail "convert --help"

# good input: convert prints a case that converts to itself (up to its comments, which
# name the file and record what [fit] and [physical] gave)
for f in "$GP_SOURCE_DIR"/examples/*.ini; do
    checks=$((checks + 1))
    if ! "$GEARPI" convert "$f" --set mc.samples=1000 >"$tmp/once.ini" 2>"$tmp/err"; then
        fail "convert $f: $(cat "$tmp/err")"; continue
    fi
    "$GEARPI" convert "$tmp/once.ini" >"$tmp/twice.ini" || { fail "convert of converted $f"; continue; }
    diff <(grep -v '^;' "$tmp/once.ini") <(grep -v '^;' "$tmp/twice.ini") >/dev/null ||
        fail "convert $f is not a fixed point"
    grep -q '^samples = 1000$' "$tmp/once.ini" || fail "convert $f: --set mc.samples not applied"
done
# -o writes the same text
checks=$((checks + 1))
"$GEARPI" convert "$GP_SOURCE_DIR/examples/c2.ini" -o "$tmp/o.ini" &&
    cmp -s "$tmp/o.ini" <("$GEARPI" convert "$GP_SOURCE_DIR/examples/c2.ini") || fail "convert -o"

echo "cli_case_errors: $checks checks, $fails failed"
[ "$fails" -eq 0 ]
