#!/usr/bin/env bash
# `cpack` makes a .deb: binary, data, man pages and completion under /usr,
# Depends naming only Debian runtime packages (each known to dpkg here, none a
# -dev), and the unpacked tree runs from anywhere.
#   deb_test.sh BUILD_DIR
set -euo pipefail
build=$(realpath "$1")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "deb_test: $*" >&2; exit 1; }

cpack --config "$build/CPackConfig.cmake" -B "$scratch/out" >"$scratch/cpack.log" 2>&1 ||
  fail "cpack: $(tail -5 "$scratch/cpack.log")"
debs=("$scratch"/out/penrelief_*.deb)
[ ${#debs[@]} = 1 ] && [ -f "${debs[0]}" ] || fail "no single .deb in $scratch/out"
deb=${debs[0]}

depends=$(dpkg-deb -f "$deb" Depends)
names=" $(tr ',' '\n' <<<"$depends" | awk '{print $1}' | tr '\n' ' ')"
for lib in libc6 libgdal32 libstdc++6 libserialport0; do
  [[ $names == *" $lib "* ]] || fail "Depends lacks $lib: $depends"
done
for name in $names; do
  [[ $name != *-dev ]] || fail "Depends names a -dev package: $name"
  dpkg-query -W "$name" >/dev/null 2>&1 || fail "Depends names $name, which dpkg does not know"
done

files=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/penrelief ./usr/share/penrelief/machines/grbl_servo_a4.toml \
         ./usr/share/penrelief/scenes/plot_a4_hachures.toml ./usr/share/penrelief/data/zion_srtm.tif \
         ./usr/share/man/man1/penrelief.1.gz ./usr/share/man/man1/penrelief-render.1.gz \
         ./usr/share/bash-completion/completions/penrelief ./usr/share/doc/penrelief/README.md; do
  grep -qxF "$f" <<<"$files" || fail "the .deb lacks $f"
done

dpkg-deb -x "$deb" "$scratch/root"
mkdir "$scratch/elsewhere" && cd "$scratch/elsewhere"
"$scratch/root/usr/bin/penrelief" --version | grep -q '^penrelief ' || fail "--version"
printf 'G21 G90\nG0 X10 Y10\nM3 S1000\nG4 P0.15\nG1 X40 Y10 F3000\nM5\nG4 P0.15\nM2\n' >job.gcode
env -u PENRELIEF_DATA "$scratch/root/usr/bin/penrelief" simulate job.gcode >/dev/null ||
  fail "the unpacked binary did not find its machine"
echo "deb_test: $(basename "$deb"), Depends: $depends"
