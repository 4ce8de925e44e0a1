#!/usr/bin/env bash
# Build the web page with Emscripten, serve it on 127.0.0.1 and let headless
# Chromium (SwiftShader WebGL) run every scene on WebGL 1 (the ES 2.0 path)
# and WebGL 2 (ES 3); the page checks pixels, anti-aliasing (an analytic
# edge's coverage with antialias on, hard edges with samples 1), the
# settings (URL and panel), the bench mode's rows and touch input, then loses the WebGL context (WEBGL_lose_context) while the
# showcase runs and checks DMGL's errors, the restore and the pixels again,
# and reports into its DOM (web/web_tests.c). Then
# the showcase and the layout (?test=2) at phone (390x844), tablet (900 px)
# and desktop (1280x800) window sizes: nothing overflows sideways and the
# canvas fills the width.
set -euo pipefail
src="$1"; work="$2"
export NODE_PATH=/usr/share/nodejs
mkdir -p "$work"
emcmake cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" >/dev/null
page_dir="$work/build/web"
test -f "$page_dir/dmgl.html" -a -f "$page_dir/dmgl.wasm"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
python3 -m http.server "$port" --bind 127.0.0.1 --directory "$page_dir" >"$work/server.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for i in $(seq 50); do curl -s "http://127.0.0.1:$port/dmgl.html" >/dev/null 2>&1 && break; sleep 0.1; done
status=0
# run_page NAME URL WEBGL SECONDS: the page (or the frame around it) in a
# 1280x800 window; it reports into its DOM
run_page() {
  local name="$1" url="$2" gl="$3" seconds="$4" profile_dir
  profile_dir=$(mktemp -d)
  timeout "$seconds" chromium --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
    --user-data-dir="$profile_dir" --window-size=1280,800 --virtual-time-budget=30000 --dump-dom \
    "http://127.0.0.1:$port/$url" 2>"$work/chromium-$name.log" >"$work/dom-$name.html" || true
  rm -rf "$profile_dir"
  sed -n '/id="result"/,/<\/pre>/p' "$work/dom-$name.html" | sed 's/<[^>]*>//g' | tee "$work/result-$name.txt"
  if grep -q "<title>DMGL TESTS PASS</title>" "$work/dom-$name.html" && grep -q "^webgl$gl: [1-9][0-9]* passed, 0 failed" "$work/result-$name.txt"; then
    :
  else
    echo "$name: FAILED (see $work/dom-$name.html, $work/chromium-$name.log)"
    status=1
  fi
}
# every scene, then the checks that follow them (SwiftShader on 2 busy
# cores: WebGL 2 took over 120 s, up to 250 s under load)
for gl in 1 2; do run_page "webgl$gl" "dmgl.html?test=1&webgl=$gl" $gl 450; done
# the showcase and the layout at a phone's, a tablet's and a desktop's width:
# an iframe of that size (web_frame.html) around the page
cp "$(dirname "$0")/web_frame.html" "$page_dir/"
run_page phone-webgl1 "web_frame.html?w=390&h=844&webgl=1" 1 120
run_page phone-webgl2 "web_frame.html?w=390&h=844&webgl=2" 2 120
run_page tablet-webgl2 "web_frame.html?w=900&h=1000&webgl=2" 2 120
run_page desktop-webgl2 "web_frame.html?w=1280&h=760&webgl=2" 2 120
exit $status
