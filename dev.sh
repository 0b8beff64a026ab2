#!/usr/bin/env bash
# One entry point on a fresh Debian 12 machine: installs the Debian packages the
# build needs (only those missing), configures and builds, then runs a job.
#   ./dev.sh demo    build, then draw Figure 13's view made for an A4 pen (bundled Zion DEM) and plot it on the simulator into out/
#   ./dev.sh test    build, then run the whole test suite
#   ./dev.sh bench   build, then run the speed-against-error benchmarks: rewrites docs/bench/
#   ./dev.sh build   build only
# PENRELIEF_WERROR=1 turns warnings into errors (CI); BUILD_DIR picks the build folder.
set -euo pipefail
cd "$(dirname "$0")"

packages=(build-essential cmake ninja-build pkg-config
          libgdal-dev libcgal-dev libgmp-dev libmpfr-dev libglm-dev
          libtomlplusplus-dev libpng-dev libgtest-dev
          libserialport-dev libusb-1.0-0-dev
          libpugixml-dev nlohmann-json3-dev libcli11-dev libmimalloc-dev
          libglfw3-dev libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libglx-mesa0 libgl1-mesa-dri libimgui-dev
          xvfb xauth python3 help2man man-db file gnuplot-nox
          clang libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "dev.sh: installing ${missing[*]}" >&2
  if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build=${BUILD_DIR:-build}
werror=OFF
[ "${PENRELIEF_WERROR:-0}" = 1 ] && werror=ON
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPENRELIEF_WERROR="$werror" >/dev/null
cmake --build "$build" -j "$(nproc)"

case "${1:-build}" in
  demo)
    mkdir -p out
    "$build/app/penrelief" demo --out out ;;
  test)
    ctest --test-dir "$build" --output-on-failure -j "$(nproc)" ;;
  bench)
    # Every bench's page, tables (CSV) and charts (gnuplot) in docs/bench/; the
    # simulator window's bench needs a display, so Xvfb stands in when none is set.
    run=()
    [ -z "${DISPLAY:-}" ] && run=(xvfb-run -a -s "-screen 0 1700x1100x24")
    "${run[@]}" "$build/bench/penrelief_bench" --out docs/bench ;;
  build) ;;
  *) echo "usage: ./dev.sh demo|test|bench|build" >&2; exit 2 ;;
esac
