#!/usr/bin/env bash
# Writes the man pages from the help text the binary prints, with help2man:
# penrelief.1 from `penrelief --help`, and penrelief-COMMAND.1 from
# `penrelief COMMAND --help` for every command `penrelief --help` lists; each
# also gzipped (-9n, as Debian installs them). The date is the commit's
# (SOURCE_DATE_EPOCH when set), so a rebuild writes the same pages.
#   tools/man_pages.sh BINARY OUTDIR
set -euo pipefail
binary=$(realpath "$1")
out=$2
mkdir -p "$out"
src=$(cd "$(dirname "$0")/.." && pwd)
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-$(git -C "$src" log -1 --format=%ct 2>/dev/null || date +%s)}
version=$("$binary" --version)  # penrelief 0.1.0 (git COMMIT)
release=$(cut -d' ' -f1,2 <<<"$version")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# The commands and their one-line briefs, from the "commands:" block of --help.
mapfile -t rows < <("$binary" --help | sed -n '/^commands:/,/^$/{/^  [a-z]/p}')
pages=(penrelief)
for row in "${rows[@]}"; do
  read -r name _ <<<"$row"
  pages+=("penrelief-$name")
done

page() {  # page NAME BRIEF PROGRAM: one page, PROGRAM being what help2man runs
  local name=$1 brief=$2 program=$3 other list=()
  for other in "${pages[@]}"; do
    [ "$other" = "$name" ] || list+=(".BR ${other//-/\\-} (1),")
  done
  list[-1]=${list[-1]%,}
  printf '%s\n' "[SEE ALSO]" "${list[@]}" >"$scratch/see_also.h2m"
  help2man --no-info --no-discard-stderr --name="$brief" --source="$release" \
    --version-string="$name ${version#penrelief }" --include="$scratch/see_also.h2m" \
    --output="$out/$name.1.tmp" "$program"
  mv "$out/$name.1.tmp" "$out/$name.1"
  gzip -9n -c "$out/$name.1" >"$out/$name.1.gz"
}

page penrelief "pen-and-ink terrain drawings from real elevation data, plotted on pen plotters" \
  "$binary"
for row in "${rows[@]}"; do
  read -r name brief <<<"$row"
  # help2man runs PROGRAM --help: a wrapper makes `penrelief NAME` one program.
  printf '#!/bin/sh\nexec "%s" %s "$@"\n' "$binary" "$name" >"$scratch/penrelief-$name"
  chmod +x "$scratch/penrelief-$name"
  page "penrelief-$name" "$brief" "$scratch/penrelief-$name"
done
