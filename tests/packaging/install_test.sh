#!/usr/bin/env bash
# Installs the build to a scratch prefix, moves the prefix, and runs
# `render DEM`, `demo` and `simulate` from an unrelated folder: the binary must
# find its data beside itself, never in the source or build tree.
#   install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$scratch/installed" >/dev/null
mv "$scratch/installed" "$scratch/moved"
prefix=$scratch/moved
bin=$prefix/bin/penrelief
mkdir "$scratch/elsewhere"
cd "$scratch/elsewhere"
unset PENRELIEF_DATA

# No path to the trees it was built in is compiled into the binary (a
# sanitized build names its source files; a compiled-in folder ends there).
for tree in "$source" "$(realpath "$build")"; do
  ! grep -qaP "\Q$tree\E(\x00|/(machines|scenes|data|share)\b)" "$bin" ||
    fail "$bin names the folder $tree"
done

for f in machines/grbl_servo_a4.toml scenes/plot_a4_hachures.toml scenes/plot_a4.toml \
         data/zion_srtm.tif; do
  [ -f "$prefix/share/penrelief/$f" ] || fail "share/penrelief/$f is not installed"
done
[ -f "$prefix/share/man/man1/penrelief-render.1.gz" ] || fail "no man page installed"
[ -f "$prefix/share/bash-completion/completions/penrelief" ] || fail "no completion installed"
[ -f "$prefix/share/doc/penrelief/README.md" ] || fail "no README installed"

# A DEM without a scene (the bundled one, as a user would name it).
"$bin" render "$prefix/share/penrelief/data/zion_srtm.tif" -o z.svg --png z.png >render.log
[ -s z.svg ] && [ -s z.png ] || fail "render DEM wrote no drawing"

# The demo's default scene and machine come from the moved prefix.
"$bin" demo --out d >demo.log
for f in plot_a4_hachures.svg plot_a4_hachures.png plot_a4_hachures.gcode plot_a4_hachures_ink.png \
         plot_a4_hachures_plot.json; do
  [ -s "d/$f" ] || fail "demo wrote no d/$f"
done
grep -qF "for $prefix/share/penrelief/machines/grbl_servo_a4.toml" demo.log ||
  fail "demo did not use the moved prefix's machine: $(cat demo.log)"

# simulate with the default machine, on a small job.
printf 'G21 G90\nG0 X10 Y10\nM3 S1000\nG4 P0.15\nG1 X40 Y10 F3000\nM5\nG4 P0.15\nM2\n' >job.gcode
"$bin" simulate job.gcode --png ink.png --report report.json >simulate.log
grep -q "\"error_replies\": 0," report.json || fail "simulate: $(cat report.json)"
[ -s ink.png ] || fail "simulate wrote no ink"

# PENRELIEF_DATA overrides the place; a wrong one, or none, is one line naming it.
cp -r "$prefix/share/penrelief" "$scratch/data copy"
PENRELIEF_DATA="$scratch/data copy" "$bin" simulate job.gcode >/dev/null
if PENRELIEF_DATA=/nonexistent "$bin" simulate job.gcode 2>err.txt; then fail "a wrong PENRELIEF_DATA ran"; fi
grep -q "PENRELIEF_DATA=/nonexistent" err.txt || fail "wrong PENRELIEF_DATA: $(cat err.txt)"
mv "$prefix/share/penrelief" "$prefix/share/elsewhere"
if "$bin" simulate job.gcode 2>err.txt; then fail "ran without its data"; fi
[ "$(wc -l <err.txt)" = 1 ] && grep -qF "$prefix/share/penrelief" err.txt &&
  grep -q "PENRELIEF_DATA" err.txt || fail "missing data: $(cat err.txt)"
echo "install_test: installed, moved and ran from $scratch/elsewhere"
