#!/usr/bin/env bash
# Build DMGL and render the gallery headless into out/gallery (index.html).
# Extra arguments go to dmgl-gallery (e.g. --profile es3 --scene lit_suzanne).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)"
./build/tools/dmgl-gallery --out out/gallery "$@"
echo "open out/gallery/index.html (build and render: ${SECONDS} s)"
