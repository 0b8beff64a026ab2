#!/usr/bin/env bash
# The bash completion script, loaded into bash as the package installs it:
# commands, each command's options (all that --help lists), and each option's
# value by its kind (files of that kind and folders, folders alone, words),
# through scripted calls of the completion function.
#   completion_test.sh COMPLETION_SCRIPT BINARY
set -uo pipefail
script=$(realpath "$1") binary=$(realpath "$2")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cd "$scratch"
mkdir sub machines
touch scene.toml dem.tif out.svg ink.png job.gcode strokes.json "my map.svg"
failures=0

# shellcheck source=/dev/null
source "$script"
[ "$(complete -p penrelief)" = "complete -F _penrelief penrelief" ] ||
  { echo "complete -p penrelief: $(complete -p penrelief 2>&1)"; failures=$((failures + 1)); }

# Completes LINE as if Tab were pressed at its end; prints the candidates sorted, one a line.
complete_line() {
  local line=$1
  read -r -a COMP_WORDS <<<"${line//=/ = }"
  [[ $line == *" " ]] && COMP_WORDS+=("")
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  COMP_LINE=$line COMP_POINT=${#line}
  COMPREPLY=()
  _penrelief
  printf '%s\n' "${COMPREPLY[@]}" | LC_ALL=C sort
}

expect() {  # expect LINE CANDIDATES...: exactly these
  local line=$1; shift
  local want got
  want=$(printf '%s\n' "$@" | LC_ALL=C sort)
  got=$(complete_line "$line")
  if [ "$got" != "$want" ]; then
    echo "'$line<TAB>' offers [${got//$'\n'/, }], wanted [${want//$'\n'/, }]"
    failures=$((failures + 1))
  fi
}

expect "penrelief ren" render
expect "penrelief p" plot ports preview
expect "penrelief --v" --version
expect "penrelief render --p" --plan --png
expect "penrelief render --png " ink.png machines sub
expect "penrelief render --png=i" ink.png
expect "penrelief render -o " out.svg "my map.svg" machines sub
expect "penrelief render --backend " cpu gl
expect "penrelief preview --coarse g" gl
expect "penrelief simulate " job.gcode machines sub
expect "penrelief simulate --trace " out.svg "my map.svg" strokes.json machines sub
expect "penrelief toolpath --machine " scene.toml machines sub
expect "penrelief toolpath " out.svg "my map.svg" strokes.json machines sub
expect "penrelief render " dem.tif ink.png job.gcode machines "my map.svg" out.svg scene.toml \
  strokes.json sub
expect "penrelief demo --out " machines sub
expect "penrelief toolpath --order-passes "
expect "penrelief completion " bash
expect "penrelief ports " -h --help

# Every option of every command is offered, as --help lists it.
commands=$("$binary" --help | sed -n '/^commands:/,/^$/{s/^  \([a-z]*\) .*/\1/p}')
[ "$(wc -w <<<"$commands")" -ge 10 ] || { echo "commands: $commands"; failures=$((failures + 1)); }
for c in $commands; do
  offered=" $(complete_line "penrelief $c -" | tr '\n' ' ') "
  for o in $("$binary" "$c" --help | sed -n '/^options:/,$p' | grep -oE '^  -[^ ]+(, -[^ ]+)?' | tr -d ','); do
    [[ $offered == *" $o "* ]] || { echo "penrelief $c -<TAB> lacks $o"; failures=$((failures + 1)); }
  done
done
echo "completion_test: $failures failures"
[ $failures -eq 0 ]
