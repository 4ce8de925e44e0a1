#!/usr/bin/env bash
# Build the libFuzzer targets with clang (ASan + UBSan) and run each for
# SECONDS (default 60), printing the executions per target.
#   scripts/fuzz.sh [SECONDS]
# Environment: FUZZ_TARGETS="image obj assimp fluid_api" (default: all
# built), DMGL_FUZZ_BUILD (default build-fuzz), FUZZ_OUT (default out/fuzz),
# FUZZ_SEED (libFuzzer's -seed: a fixed one makes a run repeatable),
# FUZZ_REPLAY="fluid_api" (targets that only replay their seeds and kept
# findings once, -runs=0, instead of exploring: CI does this for the API
# fuzzer, whose open findings are listed in docs/guide/fuzzing.md).
# New inputs the fuzzers find go to $FUZZ_OUT/corpus/<target> (the seeds in
# fuzz/corpus/ stay as they are); a finding is saved as
# $FUZZ_OUT/<target>-crash-... and makes the script exit 1 after every
# target ran. Keep a finding by fixing it and copying the file into
# fuzz/regressions/<target>/ (docs/guide/fuzzing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
bash scripts/deps.sh
dir="${DMGL_FUZZ_BUILD:-build-fuzz}"
out="${FUZZ_OUT:-out/fuzz}"
CC=clang cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDMGL_FUZZ=ON \
  -DDMGL_BUILD_TESTS=OFF -DDMGL_BUILD_TOOLS=OFF -DDMGL_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$dir" -j"$(nproc)"
targets="${FUZZ_TARGETS:-}"
if [ -z "$targets" ]; then
  for t in image obj assimp fluid_api; do
    [ -x "$dir/fuzz/fuzz_$t" ] && targets="$targets $t"
  done
fi
# The same LeakSanitizer tracer fault as in scripts/test.sh (clang 14's
# runtime has the misdetected glibc 2.19 TLS header too).
export ASAN_OPTIONS="intercept_tls_get_addr=0:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$(pwd)/fuzz/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
export DMGL_LOG=off
mkdir -p "$out"
status=0
report=()
for t in $targets; do
  mkdir -p "$out/corpus/$t"
  args=(-max_total_time="$seconds" -print_final_stats=1 -timeout=60 -rss_limit_mb=4096
        -artifact_prefix="$out/$t-")
  [ -n "${FUZZ_SEED:-}" ] && args+=(-seed="$FUZZ_SEED")
  case " ${FUZZ_REPLAY:-} " in *" $t "*) args+=(-runs=0) ;; esac
  case "$t" in
    # Mesa keeps allocations past each input (shader caches, llvmpipe's
    # JIT), which libFuzzer's per-input leak check would report
    fluid_api) args+=(-max_len=256 -detect_leaks=0 -timeout=600) ;;  # llvmpipe compiles a new shader variant in seconds, minutes on a loaded machine
    # assimp leaks inside its own C++ code on some malformed files, with
    # stacks the fast unwinder cannot attribute (fuzz/lsan.supp)
    assimp) args+=(-max_len=16384 -detect_leaks=0) ;;
    image) args+=(-max_len=16384) ;;
    *) args+=(-max_len=4096) ;;
  esac
  echo "== fuzz_$t for ${seconds} s"
  log="$out/$t.log"
  rc=0
  dirs=("$out/corpus/$t" "fuzz/corpus/$t")
  [ -d "fuzz/regressions/$t" ] && dirs+=("fuzz/regressions/$t")  # kept findings start every run
  "$dir/fuzz/fuzz_$t" "${args[@]}" "${dirs[@]}" >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  result=ok
  if [ "$rc" -ne 0 ]; then
    result="FINDING (exit $rc, see $log)"
    status=1
    grep -E "^(finding|==[0-9]+==ERROR|SUMMARY)|runtime error" "$log" | head -5 || true
  fi
  report+=("$(printf '%-10s %10s execs %8s execs/s  %s' "$t" "${execs:-?}" "${rate:-?}" "$result")")
done
echo "== fuzz summary (${seconds} s per target, $(date -u +%Y-%m-%dT%H:%MZ))"
printf '%s\n' "${report[@]}"
exit "$status"
