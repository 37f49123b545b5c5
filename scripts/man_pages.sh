#!/usr/bin/env bash
# man_pages.sh GEARPI OUTDIR: the manual pages of the program, generated with help2man from
# its --help texts: OUTDIR/gearpi.1 for the program and OUTDIR/gearpi-COMMAND.1 for each
# command that `gearpi --help` lists. The build runs it (CMakeLists.txt, target man);
# `cmake --install` puts the pages in share/man/man1. Read one with `man -l gearpi-pi.1`.
set -eu
gearpi=$1
out=$2
command -v help2man >/dev/null || { echo "man_pages: help2man is not installed (make deps)" >&2; exit 1; }
mkdir -p "$out/bin"
version=$("$gearpi" --version)
version=${version#gearpi }

# The commands and their one-line summaries: the lines of `gearpi --help` after "commands:"
# up to the first blank line, "  NAME  summary".
commands=$("$gearpi" --help | awk '/^commands:/ { on = 1; next } on && /^$/ { exit } on { print }')
[ -n "$commands" ] || { echo "man_pages: no commands in '$gearpi --help'" >&2; exit 1; }

help2man --no-info --no-discard-stderr --version-string="$version" \
  --name="random response of a spur gear pair by path integration" \
  --output="$out/gearpi.1" "$gearpi"

pages=1
while read -r name summary; do
  # help2man documents a program: a one-line wrapper named gearpi-NAME runs the command
  # (the page is gearpi-NAME(1), as git-commit(1) is git's commit)
  wrapper="$out/bin/gearpi-$name"
  printf '#!/bin/sh\nexec "%s" %s "$@"\n' "$gearpi" "$name" >"$wrapper"
  chmod +x "$wrapper"
  help2man --no-info --no-discard-stderr --version-string="$version" --name="$summary" \
    --output="$out/gearpi-$name.1" "$wrapper"
  pages=$((pages + 1))
done <<<"$commands"
rm -rf "$out/bin"
echo "man_pages: $pages pages in $out"
