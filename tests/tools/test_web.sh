#!/usr/bin/env bash
# Build the web page with Emscripten, serve it on 127.0.0.1 and let headless
# Chromium (SwiftShader WebGL) run every scene on WebGL 1 (the ES 2.0 path)
# and WebGL 2 (ES 3); the page checks pixels and reports into its DOM.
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
for gl in 1 2; do
  profile_dir=$(mktemp -d)
  timeout 120 chromium --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
    --user-data-dir="$profile_dir" --virtual-time-budget=30000 --dump-dom \
    "http://127.0.0.1:$port/dmgl.html?test=1&webgl=$gl" 2>"$work/chromium$gl.log" >"$work/dom$gl.html" || true
  rm -rf "$profile_dir"
  sed -n '/id="result"/,/<\/pre>/p' "$work/dom$gl.html" | sed 's/<[^>]*>//g' | tee "$work/result$gl.txt"
  if grep -q "<title>DMGL TESTS PASS</title>" "$work/dom$gl.html" && grep -q "^webgl$gl: [1-9][0-9]* passed, 0 failed" "$work/result$gl.txt"; then
    :
  else
    echo "WebGL $gl: FAILED (see $work/dom$gl.html, $work/chromium$gl.log)"
    status=1
  fi
done
exit $status
