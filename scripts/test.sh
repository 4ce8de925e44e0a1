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
  # intercept_tls_get_addr=0: GCC 12's runtime takes a dynamic TLS block
  # whose address is 16 past a page boundary for a glibc 2.19 header, reads
  # a bogus range from it and LeakSanitizer's tracer faults at exit
  # ("Tracer caught signal 11", google/sanitizers#1322); llvmpipe's dlopened
  # driver lands there on every run of test_fog.es1. Static TLS and every
  # stack and heap are still scanned.
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:intercept_tls_get_addr=0:${ASAN_OPTIONS:-}"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
  export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
fi
cmake -S . -B "$dir" -G Ninja "${opts[@]}" >/dev/null
cmake --build "$dir" -j"$(nproc)"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" "$@"
