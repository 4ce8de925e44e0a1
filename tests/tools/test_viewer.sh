#!/usr/bin/env bash
# Start dmgl-viewer in a real window under Xvfb, drive it with X input
# events (xdotool), take screenshots through its key binding and check them.
set -euo pipefail
viewer="$1"; out="$2"; checker="$3"
rm -rf "$out"; mkdir -p "$out"
if [ -z "${DMGL_VIEWER_INNER:-}" ]; then
  export DMGL_VIEWER_INNER=1
  exec xvfb-run -a -s "-screen 0 1024x768x24" bash "$0" "$@"
fi
"$viewer" --scene lit_suzanne --profile es3 --size 640x480 --paused --screenshot-dir "$out" >"$out/viewer.log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT
win=$(xdotool search --sync --onlyvisible --name "DMGL viewer" | head -1)
sleep 1
key() { xdotool key --window "$win" "$1"; sleep 0.6; }
key p                                   # 000: the scene as started
xdotool mousemove --window "$win" 320 240; sleep 0.3
xdotool mousedown 1; sleep 0.3
xdotool mousemove --window "$win" 370 250; sleep 0.3
xdotool mousemove --window "$win" 420 260; sleep 0.3
xdotool mouseup 1; sleep 0.6
key p                                   # 001: after orbiting by a drag
key minus; key minus; key p             # 002: zoomed out
xdotool key --window "$win" 1 2>/dev/null || true  # the switch closes this window: the key-up may find it gone
sleep 1.5                               # ... and opens a new one
win=$(xdotool search --sync --onlyvisible --name "DMGL viewer" | head -1)
key p                                   # 003: same scene on the fixed pipeline (es1)
xdotool key --window "$win" q 2>/dev/null || true  # quits: the key-up may find the window gone
wait $pid
trap - EXIT
ls "$out"/viewer-00{0,1,2,3}.png >/dev/null
"$checker" "$out"
grep -q "scene lit_suzanne on es1" "$out/viewer.log"
echo "viewer: 4 passed, 0 failed"
