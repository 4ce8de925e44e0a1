#!/usr/bin/env bash
# The web page's bench mode (?bench=SECONDS) in headless Chromium beside the
# native dmgl-bench, for the same 2D fluid cases, with the web/native ratio
# of each.
#
#   scripts/bench-web.sh [--seconds S] [--cases "64:20 32:20"] [--rounds N]
#                        [--out DIR] [--native-build DIR] [--web-build DIR]
#
# Builds the page (emcmake, into --web-build, default build-web-bench) and
# dmgl-bench (--native-build, default build), runs the page on WebGL 2 (every
# float storage it renders: rgba32f, rgba16f) and WebGL 1, each case for S
# seconds (default 4), and `dmgl-bench --suite fluid2d --case` for each case,
# native and web in alternating rounds (default 2; each row the best round:
# a busy machine only ever adds time).
# Chromium runs WebGL through ANGLE on the same Mesa llvmpipe as the native
# bench (--use-angle=gl-egl), so the ratio compares DMGL's two builds on one
# renderer. Writes into DIR (default out/bench):
#   native.csv   dmgl-bench's rows (suite,case,backend,metric,value,unit,threads,storage,grid)
#   web.csv      the page's rows, same columns (backend webgl1 / webgl2)
#   web_vs_native.csv  suite,case,metric,web_backend,web_storage,native_backend,native_storage,web,native,ratio
# and prints the ratio table: WebGL 2 against es3, WebGL 1 against es2, with
# the same storage where native has it, else native's own choice.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=4 cases="64:20" rounds=2 out=out/bench native_build=build web_build=build-web-bench
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --cases) cases="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --native-build) native_build="$2"; shift 2 ;;
    --web-build) web_build="$2"; shift 2 ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    *) echo "bench-web.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
export NODE_PATH=/usr/share/nodejs

if [ ! -x "$native_build/tools/dmgl-bench" ]; then
  cmake -S "$root" -B "$native_build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$native_build" --target dmgl-bench >/dev/null
emcmake cmake -S "$root" -B "$web_build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$web_build" --target dmgl-web >/dev/null
page_dir="$web_build/web"
test -f "$page_dir/dmgl.html"

# native: one dmgl-bench run per case, rows gathered into native-rounds.csv
header="suite,case,backend,metric,value,unit,threads,storage,grid"
echo "$header" >"$out/native-rounds.csv"
run_native() {
  for c in $cases; do
    n=${c%%:*} it=${c##*:}
    "$native_build/tools/dmgl-bench" --suite fluid2d --case "fluid ${n}x${n} iters=${it}" --out "$out/native-run" \
      --csv "$out/native-run/results.csv" >"$out/native-run.log" 2>&1
    grep -F "\"fluid ${n}x${n} iters=${it}\"" "$out/native-run/results.csv" >>"$out/native-rounds.csv" || true
  done
}

# web: a server that serves the page and takes the rows it POSTs
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
python3 - "$page_dir" "$port" "$out" >"$out/web-server.log" 2>&1 <<'EOF' &
import http.server, sys, os, functools
page, port, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
class H(http.server.SimpleHTTPRequestHandler):
    def do_POST(self):
        body = self.rfile.read(int(self.headers.get('Content-Length', 0)))
        with open(os.path.join(out, 'web-post.csv'), 'wb') as f:
            f.write(body)
        self.send_response(200); self.end_headers()
http.server.ThreadingHTTPServer(('127.0.0.1', port), functools.partial(H, directory=page)).serve_forever()
EOF
server=$!
chrome=
cleanup() { kill $server 2>/dev/null || true; [ -n "$chrome" ] && kill $chrome 2>/dev/null || true; }
trap cleanup EXIT
for i in $(seq 50); do curl -s "http://127.0.0.1:$port/dmgl.html" >/dev/null 2>&1 && break; sleep 0.1; done

# run_web WEBGL STORAGE: the page's rows for every case, appended to web-rounds.csv
echo "$header" >"$out/web-rounds.csv"
run_web() {
  local gl="$1" storage="$2" profile_dir
  for c in $cases; do
    n=${c%%:*} it=${c##*:}
    rm -f "$out/web-post.csv"
    profile_dir=$(mktemp -d)
    chromium --headless=new --no-sandbox --use-angle=gl-egl --ignore-gpu-blocklist \
      --disable-background-networking --disable-component-update --disable-sync --no-first-run --disable-quic \
      --user-data-dir="$profile_dir" --window-size=800,600 \
      "http://127.0.0.1:$port/dmgl.html?bench=$seconds&webgl=$gl&storage=$storage&grid=$n&iters=$it&post=1" \
      >"$out/chromium-webgl$gl.log" 2>&1 &
    chrome=$!
    local limit=$(( 120 + 4 * ${seconds%.*} ))
    for i in $(seq $((limit * 10))); do [ -s "$out/web-post.csv" ] && break; sleep 0.1; done
    kill $chrome 2>/dev/null || true; wait $chrome 2>/dev/null || true; chrome=
    rm -rf "$profile_dir"
    if [ -s "$out/web-post.csv" ]; then tail -n +2 "$out/web-post.csv" >>"$out/web-rounds.csv"
    else echo "bench-web.sh: no rows from WebGL $gl ($storage, ${n}x${n} iters=$it); see $out/chromium-webgl$gl.log" >&2; fi
  done
}
for r in $(seq "$rounds"); do
  echo "round $r of $rounds: native" >&2; run_native
  echo "round $r of $rounds: web" >&2; run_web 2 all; run_web 1 rgba16f
done
cpu=$(grep -m1 "^CPU:" "$out/native-run.log" | sed 's/^CPU: //')

python3 - "$out" "$cpu" <<'EOF'
import csv, sys, os
out, cpu = sys.argv[1], sys.argv[2]
def rows(p):
    with open(p) as f: return list(csv.DictReader(f))
def best(rs, path):
    """each row's best round: the lowest time, the highest rate"""
    keep = {}
    for r in rs:
        k = (r['suite'], r['case'], r['backend'], r['metric'], r['storage'])
        v = float(r['value'])
        low = r['unit'] in ('ms', 's')  # times; rates (and constant counts) keep the highest
        if k not in keep or (v < float(keep[k]['value']) if low else v > float(keep[k]['value'])): keep[k] = r
    with open(path, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=rs[0].keys() if rs else ['suite'])
        w.writeheader(); w.writerows(keep.values())
    return list(keep.values())
native = best(rows(os.path.join(out, 'native-rounds.csv')), os.path.join(out, 'native.csv'))
web = best(rows(os.path.join(out, 'web-rounds.csv')), os.path.join(out, 'web.csv'))
peer = {'webgl2': 'es3', 'webgl1': 'es2'}
res = []
for w in web:
    if w['metric'] not in ('steps_per_s', 'fps_render_256'): continue
    cands = [n for n in native if n['case'] == w['case'] and n['metric'] == w['metric'] and n['backend'] == peer[w['backend']]]
    same = [n for n in cands if n['storage'] == w['storage']]
    for n in (same or cands)[:1]:
        res.append((w['suite'], w['case'], w['metric'], w['backend'], w['storage'], n['backend'], n['storage'],
                    float(w['value']), float(n['value'])))
with open(os.path.join(out, 'web_vs_native.csv'), 'w', newline='') as f:
    c = csv.writer(f)
    c.writerow(['suite', 'case', 'metric', 'web_backend', 'web_storage', 'native_backend', 'native_storage', 'web', 'native', 'ratio'])
    for r in res: c.writerow(list(r) + ['%.4f' % (r[7] / r[8] if r[8] else 0)])
print('CPU: %s; web: headless Chromium, ANGLE over llvmpipe; native: dmgl-bench, llvmpipe' % cpu)
print('| case | metric | web | storage | native | storage | web | native | web/native |')
print('|---|---|---|---|---|---|---:|---:|---:|')
for r in res:
    print('| %s | %s | %s | %s | %s | %s | %.1f | %.1f | %.2f |' % (r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[7] / r[8] if r[8] else 0))
EOF
echo "wrote $out/native.csv, $out/web.csv, $out/web_vs_native.csv"
