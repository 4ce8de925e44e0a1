#!/usr/bin/env bash
# Start dmgl-viewer in a real window under Xvfb, drive it with X input
# events (xdotool), take screenshots through its key binding and check them.
# Every wait is bounded: the whole run under `timeout`, each window search
# under its own, so a viewer that fails to open a window fails the test
# instead of hanging it.
set -euo pipefail
viewer="$1"; out="$2"; checker="$3"
if [ -z "${DMGL_VIEWER_INNER:-}" ]; then
  rm -rf "$out"; mkdir -p "$out"
  export DMGL_VIEWER_INNER=1
  # -k: a run that ignores TERM is killed 5 s later
  exec timeout -k 5 100 xvfb-run -a -s "-screen 0 1024x768x24" bash "$0" "$@"
fi
"$viewer" --scene lit_suzanne --profile es3 --size 640x480 --paused --screenshot-dir "$out" >"$out/viewer.log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT
fail() { { echo "viewer: $*"; echo "--- viewer.log:"; cat "$out/viewer.log" || true; } >&2; exit 1; }
# The window named for the profile (its title is "DMGL viewer"; a window of
# the profile before a switch may still be mapped for a moment).
find_window() {
  local w
  w=$(timeout 20 xdotool search --sync --onlyvisible --name "DMGL viewer" 2>/dev/null | tail -1) || true
  [ -n "$w" ] || fail "no viewer window within 20 s ($1)"
  echo "$w"
}
alive() { kill -0 $pid 2>/dev/null || fail "the viewer exited early ($1)"; }
win=$(find_window "start")
sleep 1
key() { alive "before key $1"; timeout 5 xdotool key --window "$win" "$1"; sleep 0.6; }
key p                                   # 000: the scene as started
timeout 5 xdotool mousemove --window "$win" 320 240; sleep 0.3
timeout 5 xdotool mousedown 1; sleep 0.3
timeout 5 xdotool mousemove --window "$win" 370 250; sleep 0.3
timeout 5 xdotool mousemove --window "$win" 420 260; sleep 0.3
timeout 5 xdotool mouseup 1; sleep 0.6
key p                                   # 001: after orbiting by a drag
key minus; key minus; key p             # 002: zoomed out
timeout 5 xdotool key --window "$win" 1 2>/dev/null || true  # the switch closes this window: the key-up may find it gone
for _ in $(seq 50); do                  # ... and opens a new one (the log says when)
  grep -q "scene lit_suzanne on es1" "$out/viewer.log" && break
  alive "switching to es1"; sleep 0.2
done
grep -q "scene lit_suzanne on es1" "$out/viewer.log" || fail "no switch to es1 within 10 s"
sleep 0.5
win=$(find_window "after the switch to es1")
key p                                   # 003: same scene on the fixed pipeline (es1)
timeout 5 xdotool key --window "$win" q 2>/dev/null || true  # quits: the key-up may find the window gone
for _ in $(seq 50); do kill -0 $pid 2>/dev/null || break; sleep 0.2; done
kill -0 $pid 2>/dev/null && fail "the viewer did not quit on q within 10 s"
wait $pid || fail "the viewer exited with an error"
trap - EXIT
ls "$out"/viewer-00{0,1,2,3}.png >/dev/null || fail "screenshots missing"
"$checker" "$out"
echo "viewer: 4 passed, 0 failed"
