#!/usr/bin/env bash
# dmgl-bench runs every suite (quick, one effects scene) and writes what it
# promises: the CSV rows suite,case,backend,metric,value,unit,threads,
# storage,grid with finite values, the classic fluid2d table, the per-pass
# table, the plots and the GL calls per frame of the effects scene; then a
# second run with --case keeps only that case's rows in every suite, and
# --compare prints each metric's ratio to the first run.
# A smoke run: it checks that the numbers exist, never what they are.
set -euo pipefail
bench="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
"$bench" --quick --suite effects --case fog_suzanne --out "$out" --csv "$out/effects.csv" > "$out/stdout.md" \
  2> "$out/stderr.log" || { echo "dmgl-bench effects failed:"; tail -20 "$out/stderr.log"; exit 1; }
"$bench" --quick --suite fluid2d --suite volume --out "$out" --csv "$out/results.csv" >> "$out/stdout.md" \
  2>> "$out/stderr.log" || { echo "dmgl-bench failed:"; tail -20 "$out/stderr.log"; exit 1; }
fail=0 total=0
# Checks read their whole input: under pipefail, a `grep -q` that stops at
# the first match kills its writer with SIGPIPE and fails the pipeline (an
# intermittent FAIL on a large CSV).
check() {
  total=$((total+1))
  if eval "$2"; then echo "  ok   $1"; else echo "  FAIL $1"; fail=$((fail+1)); fi
}
csv="$out/all.csv"
cat "$out/results.csv" > "$csv"
tail -n +2 "$out/effects.csv" >> "$csv"
check "CSV header" '[ "$(head -1 "$csv")" = "suite,case,backend,metric,value,unit,threads,storage,grid" ]'
for s in effects fluid2d volume; do
  check "rows of suite $s" 'grep -q "^$s," "$csv"'
done
check "every value finite" '! tail -n +2 "$csv" | awk -F, "{print \$(NF-1)}" | grep -iE "nan|inf" >/dev/null'
check "classic fluid2d table" 'grep -q "the classic table" "$out/stdout.md"'
check "per-pass table" 'grep -q "each alone, against the bare pass" "$out/stdout.md"'
check "bands speedup row (llvmpipe)" 'grep -q "bands_speedup" "$csv" || ! grep -q llvmpipe "$out/stdout.md"'
for p in effects_fps_320x240 effects_fps_1280x720 fluid2d_steps_vs_grid fluid2d_divergence_vs_time \
         volume_render_256x256 volume_solver_steps; do
  check "plot $p.png" '[ -s "$out/$p.png" ]'
done
check "every fluid2d and volume row states threads, storage and grid" \
  '! grep -E "^(fluid2d|volume)," "$csv" | awk -F, "{n=NF; if (\$(n-2) < 1 || \$(n-1) == \"\" || \$n == \"\") print}" | grep . >/dev/null'
check "effects rows state the frame size as grid" 'grep "^effects," "$csv" | grep ",1,rgba8,320x240$" >/dev/null'
if grep -q "^effects,.*,gl_calls," "$csv"; then
  for k in "" _state _vertex _uniform _draw _query _upload _other; do
    check "effects gl_calls$k rows" 'grep -q "^effects,\"fog_suzanne[a-z_]* [0-9x]*\",es[123],gl_calls$k," "$csv"'
  done
  check "GL calls table" 'grep -q "GL calls per frame" "$out/stdout.md"'
else
  echo "  (GL call counting not built in: no gl_calls rows)"
fi
# --case filters every suite; --compare gives the ratio to the first run
"$bench" --quick --suite fluid2d --suite volume --case "smoke 32^3 256x256" --out "$out/again" \
  --csv "$out/again.csv" --compare "$out/results.csv" > "$out/again.md" 2> "$out/again.log" ||
  { echo "dmgl-bench --case --compare failed:"; tail -20 "$out/again.log"; exit 1; }
check "--case keeps only its rows" '[ "$(tail -n +2 "$out/again.csv" | grep -vc "smoke 32^3 256x256")" = 0 ] && grep -q "smoke 32^3 256x256" "$out/again.csv"'
check "--case skips the other fluid2d and volume cases" '! grep -q "^fluid2d," "$out/again.csv" && ! grep -q "fluid3d" "$out/again.csv"'
rows=$(($(wc -l < "$out/again.csv") - 1))
check "--compare matches every row of the filtered run" 'grep -q "^$rows of $rows rows matched" "$out/again.md"'
check "--compare writes the ratios" '[ "$(head -1 "$out/again/compare.csv")" = "suite,case,backend,metric,old,new,ratio" ] && [ "$(($(wc -l < "$out/again/compare.csv") - 1))" = "$rows" ]'
check "--compare with a missing file fails" '! "$bench" --quick --suite volume --case "no such case" --out "$out/none" --csv "$out/none.csv" --compare "$out/missing.csv" > /dev/null 2>&1'
# the anti-aliasing suite: samples 4 against samples 1, CPU and wall time
"$bench" --quick --suite antialias --case lit_suzanne --out "$out/aa" --csv "$out/aa.csv" > "$out/aa.md" 2> "$out/aa.log" ||
  { echo "dmgl-bench antialias failed:"; tail -20 "$out/aa.log"; exit 1; }
check "antialias rows: multisampled and forced supersampled es2" \
  'grep -q "^antialias,\"lit_suzanne multisampled\",es2,cpu_ratio," "$out/aa.csv" && grep -q "^antialias,\"lit_suzanne supersampled\",es2,wall_ratio," "$out/aa.csv"'
check "antialias table" 'grep -q "Anti-aliasing cost" "$out/aa.md"'
echo "bench: $((total - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
