#!/usr/bin/env bash
# Build DMGL and run the whole test suite (CTest; labels es1, es2, es3, cpu).
#   scripts/test.sh             release build in build/
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan (leak checking on) in build-asan/
# Further arguments go to ctest (e.g. -L es2, -R fog).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
dir=build
opts=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
if [ "${1:-}" = "--sanitize" ]; then
  shift
  dir=build-asan
  opts=(-DCMAKE_BUILD_TYPE=Debug -DDMGL_SANITIZE=ON)
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:${ASAN_OPTIONS:-}"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
  export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
fi
cmake -S . -B "$dir" -G Ninja "${opts[@]}" >/dev/null
cmake --build "$dir" -j"$(nproc)"
ctest_args=()
if [ "$dir" = build-asan ]; then
  # LeakSanitizer's exit-time scan stops the world with ptrace; now and then
  # its tracer faults while llvmpipe's threads wind down ("Tracer caught
  # signal 11 ... LeakSanitizer has encountered a fatal error") and the
  # test fails without any finding. A test that fails twice is reported.
  ctest_args+=(--repeat until-pass:2)
fi
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" "${ctest_args[@]}" "$@"
