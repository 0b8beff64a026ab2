#!/usr/bin/env bash
# By hand, not in CI: cncjs (from npm, into a temporary prefix) against the
# served plotter. Its server runs on localhost; cncjs_drive.js drives it
# headless through socket.io: connect, $$, load a job, run, Stop ('!' then
# 0x18), reconnect, run again, checking Idle after the job, the pen off after
# M5 and no Alarm after Stop.
#   tests/senders/cncjs_by_hand.sh [BUILD_DIR]      (needs node and npm)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
penrelief=$PWD/$build/app/penrelief
tmp=$(mktemp -d /tmp/penrelief_cncjs_XXXXXX)
cleanup() { kill "${cncjs_pid:-}" "${served_pid:-}" 2>/dev/null || true; wait 2>/dev/null || true; }
trap cleanup EXIT

echo "== npm install cncjs@1.11 socket.io-client@2 jsonwebtoken into $tmp"
npm install --prefix "$tmp" --no-audit --no-fund --loglevel=error \
  cncjs@1.11 socket.io-client@2 jsonwebtoken >"$tmp/npm.log" 2>&1
echo "cncjs $(node -p "require('$tmp/node_modules/cncjs/package.json').version")"

echo "== the served plotter"
"$penrelief" simulate --pty --speed 1 --link "$tmp/plotter" --report "$tmp/report.json" \
  >"$tmp/device.txt" &
served_pid=$!
sleep 0.5
echo "device $(cat "$tmp/device.txt"), linked at $tmp/plotter"

# A small job: three strokes, a minute of plotting at real time.
python3 - "$tmp/job.gcode" <<'EOF'
import math, sys
lines = ["G21 G90", "M5", "G4 P0.15"]
for k in range(3):
    cx, cy = 60 + 45 * k, 150
    lines += ["G0 X%.3f Y%.3f" % (cx + 30, cy), "M3 S1000", "G4 P0.15"]
    for i in range(1, 241):
        a = 2 * math.pi * i / 240
        lines.append("G1 X%.3f Y%.3f F1500" % (cx + 30 * math.cos(a), cy + 30 * math.sin(a)))
    lines += ["M5", "G4 P0.15"]
lines += ["G0 X0 Y0", "M2"]
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
EOF

echo "== cncjs on 127.0.0.1:8000"
printf '{"secret": "penrelief-by-hand", "state": {"checkForUpdates": false}}\n' >"$tmp/cncrc"
"$tmp/node_modules/.bin/cncjs" --host 127.0.0.1 --port 8000 --config "$tmp/cncrc" \
  --controller Grbl >"$tmp/cncjs.log" 2>&1 &
cncjs_pid=$!
for _ in $(seq 60); do
  (echo >/dev/tcp/127.0.0.1/8000) 2>/dev/null && break
  sleep 0.5
done

echo "== drive it"
status=0
NODE_PATH="$tmp/node_modules" node tests/senders/cncjs_drive.js http://127.0.0.1:8000 \
  penrelief-by-hand "$tmp/plotter" "$tmp/job.gcode" || status=$?
kill -TERM "$served_pid"
wait "$served_pid" || true
served_pid=
echo "== the plotter's report"
cat "$tmp/report.json"
exit $status
