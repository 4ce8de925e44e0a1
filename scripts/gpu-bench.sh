#!/usr/bin/env bash
# The benchmark on a real GPU: build DMGL (release, GL call counting on),
# record the renderer and driver, run dmgl-bench on the EGL platform that
# serves a GL ES driver headless (the EGL device platform on NVIDIA), write
# its CSV, tables and plots under the output folder, and run the test
# suite's es2 and es3 labels there too. Exits non-zero on any GL error
# logged by the bench, a case that failed, or a failed test.
# On llvmpipe (or another software rasteriser) it says so and still runs
# everything, so that the script itself is tested anywhere.
#
#   bash scripts/gpu-bench.sh [--quick] [--out DIR] [--build DIR] [--platform P] [-- BENCH ARGS...]
#     --quick     the bench's quick run and a short subset of the es2/es3 tests
#     --out DIR   output folder (default out/gpu-bench/<renderer>-<date>)
#     --build DIR build folder (default build-gpu)
#     --platform  auto (default: surfaceless, then device, then pbuffer), device, surfaceless, pbuffer
# Needs: what scripts/deps.sh installs, and the GPU's GL ES / EGL driver.
set -uo pipefail
cd "$(dirname "$0")/.."
quick=0 out="" build=build-gpu platform=auto bench_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --out) out="$2"; shift ;;
    --build) build="$2"; shift ;;
    --platform) platform="$2"; shift ;;
    --) shift; bench_args=("$@"); break ;;
    -h|--help) sed -n 2,17p "$0"; exit 0 ;;
    *) echo "gpu-bench: unknown argument $1 (--help)"; exit 2 ;;
  esac
  shift
done

status=0
fail() { echo "gpu-bench: FAIL: $*"; status=1; }

echo "== build ($build)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDMGL_GL_COUNT=ON > /dev/null ||
  { echo "gpu-bench: cmake failed"; exit 1; }
cmake --build "$build" -j"$(nproc)" > "$build/gpu-bench-build.log" 2>&1 ||
  { tail -30 "$build/gpu-bench-build.log"; echo "gpu-bench: build failed"; exit 1; }
bench="$build/tools/dmgl-bench"

# What serves the contexts: the bench's header names renderer, version and EGL platform per profile.
probe=$("$bench" --platform "$platform" --suite volume --case "no such case" --quick --out /tmp/dmgl-gpu-probe.$$ \
        --csv /tmp/dmgl-gpu-probe.$$/probe.csv 2>&1)
rm -rf /tmp/dmgl-gpu-probe.$$
renderer=$(printf '%s\n' "$probe" | sed -n 's/^es3: //p' | head -1)
[ -n "$renderer" ] || renderer=$(printf '%s\n' "$probe" | sed -n 's/^es2: //p' | head -1)
if [ -z "$renderer" ]; then
  printf '%s\n' "$probe"
  echo "gpu-bench: no OpenGL ES 2/3 context on platform $platform"
  exit 1
fi
software=0
case "$renderer" in *llvmpipe*|*softpipe*|*swrast*|*SwiftShader*|*"Software Rasterizer"*) software=1 ;; esac
if [ -z "$out" ]; then
  tag=$(printf '%s' "$renderer" | sed 's/ (.*//; s/[^A-Za-z0-9]\+/-/g; s/-$//' | cut -c1-40)
  out="out/gpu-bench/${tag:-gpu}-$(date -u +%Y%m%d-%H%M)"
fi
mkdir -p "$out"
{
  echo "# DMGL on $renderer"
  echo
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD 2>/dev/null || echo ' (with local changes)')"
  echo "- CPU: $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1) ($(nproc) threads)"
  printf '%s\n' "$probe" | sed -n 's/^\(es[123]\): /- \1: /p'
  command -v nvidia-smi > /dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader |
    sed 's/^/- nvidia-smi: /'
  [ "$software" = 1 ] && echo "- **software rasteriser: these are CPU numbers, not a GPU's**"
} > "$out/machine.md"
cat "$out/machine.md"
if [ "$software" = 1 ]; then
  echo "gpu-bench: the renderer is a software rasteriser ($renderer), not a GPU: running anyway"
fi

echo "== bench (out: $out)"
args=(--platform "$platform" --out "$out" --csv "$out/results.csv")
[ "$quick" = 1 ] && args+=(--quick --frames 3)
DMGL_LOG=warn "$bench" "${args[@]}" "${bench_args[@]}" > "$out/results.md" 2> "$out/bench.log"
rc=$?
[ "$rc" -eq 0 ] || fail "dmgl-bench exited with $rc (see $out/bench.log)"
# GL errors the library logged, and cases that could not run
gl_errors=$(grep -E "GL_INVALID|GL_OUT_OF_MEMORY|GL error|DG_ERR_GL" "$out/bench.log" | sort | uniq -c)
[ -z "$gl_errors" ] || { printf '%s\n' "$gl_errors"; fail "GL errors during the bench"; }
failed=$(grep -E " failed: |unavailable: " "$out/bench.log" | sort | uniq -c)
[ -z "$failed" ] || { printf '%s\n' "$failed"; fail "cases that failed or contexts unavailable"; }
rows=$(($(wc -l < "$out/results.csv" 2> /dev/null || echo 1) - 1))
[ "$rows" -gt 0 ] || fail "no rows in $out/results.csv"
echo "$rows rows in $out/results.csv; plots: $(ls "$out"/*.png 2> /dev/null | wc -l)"

echo "== tests (ctest -L es2, -L es3)"
ctest_args=(--test-dir "$build" --output-on-failure -j"$(nproc)")
[ "$quick" = 1 ] && ctest_args+=(-R "test_context|test_gl_count|test_lit\.|test_fog")
for label in es2 es3; do
  ctest "${ctest_args[@]}" -L "$label" > "$out/ctest-$label.log" 2>&1 || fail "ctest -L $label (see $out/ctest-$label.log)"
  grep -E "tests passed|tests failed" "$out/ctest-$label.log" | sed "s/^/  $label: /"
done

{
  echo
  echo "- bench: $rows rows, exit $rc; GL errors: $( [ -z "$gl_errors" ] && echo none || echo yes )"
  for label in es2 es3; do
    echo "- ctest -L $label: $(grep -E 'tests passed|tests failed' "$out/ctest-$label.log" | head -1)"
  done
  echo "- result: $( [ "$status" = 0 ] && echo pass || echo FAIL )"
} >> "$out/machine.md"
echo "gpu-bench: $( [ "$status" = 0 ] && echo pass || echo FAIL ) ($out)"
exit "$status"
