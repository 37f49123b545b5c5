# Sourced by the shell tests (tests/cli_*.sh; this file's name is outside that pattern, so it
# is not a test itself): a scratch directory removed when the test exits, and the two sets
# of assertion helpers the tests use.
#   gp_scratch [TEMPLATE]          a new directory in $work (mktemp -d TEMPLATE)
#   check DESCRIPTION COMMAND...   runs COMMAND; prints "ok: ..." or "FAIL: ..." (fail=1)
#   ok | bad MESSAGE | expect GOT WANTED WHAT | awk_true CONDITION
#                                  counted in $checks and $fails (bad prints to stderr)
#   gp_interrupt CKPT SIGNAL COMMAND...
#                                  runs COMMAND in the background, sends SIGNAL once the
#                                  checkpoint file CKPT exists (or COMMAND has ended) and
#                                  prints COMMAND's exit status

gp_scratch() {
    work=$(mktemp -d "$@") || exit 1
    trap 'rm -rf "$work"' EXIT
}

fail=0
check() { # check DESCRIPTION COMMAND...
    local what=$1
    shift
    if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi
}

fails=0
checks=0
ok() { checks=$((checks + 1)); }
bad() { checks=$((checks + 1)); fails=$((fails + 1)); echo "FAIL: $*" >&2; }
expect() { if [ "$1" = "$2" ]; then ok; else bad "$3: got '$1', expected '$2'"; fi; }
# true if the awk condition holds
awk_true() { awk "BEGIN { exit !($1) }"; }

gp_interrupt() {
  local ck=$1 sig=$2
  shift 2
  "$@" &
  local pid=$!
  while [ ! -e "$ck" ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done
  kill -s "$sig" $pid 2>/dev/null
  wait $pid
  echo $?
}
