#!/usr/bin/env bash
# dmgl-bench runs every suite (quick, one effects scene) and writes what it
# promises: the CSV rows suite,case,backend,metric,value,unit with finite
# values, the classic fluid2d table, the per-pass table and the plots.
# A smoke run: it checks that the numbers exist, never what they are.
set -euo pipefail
bench="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
"$bench" --quick --suite effects --case fog_suzanne --suite fluid2d --suite volume \
  --out "$out" --csv "$out/results.csv" > "$out/stdout.md" 2> "$out/stderr.log" ||
  { echo "dmgl-bench failed:"; tail -20 "$out/stderr.log"; exit 1; }
fail=0 total=0
check() {
  total=$((total+1))
  if eval "$2"; then echo "  ok   $1"; else echo "  FAIL $1"; fail=$((fail+1)); fi
}
csv="$out/results.csv"
check "CSV header" '[ "$(head -1 "$csv")" = "suite,case,backend,metric,value,unit" ]'
for s in effects fluid2d volume; do
  check "rows of suite $s" 'grep -q "^$s," "$csv"'
done
check "every value finite" '! tail -n +2 "$csv" | awk -F, "{print \$(NF-1)}" | grep -qiE "nan|inf"'
check "classic fluid2d table" 'grep -q "the classic table" "$out/stdout.md"'
check "per-pass table" 'grep -q "each alone, against the bare pass" "$out/stdout.md"'
check "bands speedup row (llvmpipe)" 'grep -q "bands_speedup" "$csv" || ! grep -q llvmpipe "$out/stdout.md"'
for p in effects_fps_320x240 effects_fps_1280x720 fluid2d_steps_vs_grid fluid2d_divergence_vs_time \
         volume_render_256x256 volume_solver_steps; do
  check "plot $p.png" '[ -s "$out/$p.png" ]'
done
echo "bench: $((total - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
