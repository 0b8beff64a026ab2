#!/usr/bin/env bash
# The drawings a pure refactor must leave byte for byte the same: the SVGs of
# Figures 13 to 17, plot_a4, plot_a4_hachures, zion_map and the far-field bench
# views, and plot_a4's G-code for the A4 machine, with their SHA-256 sums.
#   tools/drawing_digests.sh [BUILD_DIR] OUT_DIR     then: diff A/SHA256SUMS B/SHA256SUMS
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -eq 1 ]; then build=build; out=$1; else build=$1; out=$2; fi
p=$build/app/penrelief
mkdir -p "$out"
for s in scenes/fig13 scenes/fig14 scenes/fig15 scenes/fig16 scenes/fig17 scenes/plot_a4 \
         scenes/plot_a4_hachures scenes/zion_map bench/scenes/zion_whole \
         bench/scenes/n57e011_across bench/scenes/mongon_across; do
  "$p" render "$s.toml" -o "$out/$(basename "$s").svg" >/dev/null 2>&1 &
  [ "$(jobs -r | wc -l)" -ge "$(nproc)" ] && wait -n
done
wait
"$p" render scenes/plot_a4.toml --machine machines/grbl_servo_a4.toml -o "$out/plot_a4_m.svg" \
  --strokes "$out/plot_a4_m.json" >/dev/null 2>&1
"$p" toolpath "$out/plot_a4_m.json" --machine machines/grbl_servo_a4.toml \
  -o "$out/plot_a4.gcode" >/dev/null 2>&1
(cd "$out" && sha256sum ./*.svg ./*.gcode > SHA256SUMS)
echo "$out/SHA256SUMS"
