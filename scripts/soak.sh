#!/usr/bin/env bash
# Soak every fluid engine, storage format and profile (tools/soak/soak.c):
# 10,000 steps in 2D and 1,000 in 3D with splats and a moving obstacle,
# checking finite fields, flat RSS and file descriptors, no GL error and no
# drift in time per step. --short (CI) takes 400 and 60 steps.
#   scripts/soak.sh [--short] [--case TEXT]
# Builds dmgl-soak in $DMGL_BUILD_DIR (default build/, as scripts/test.sh);
# results also go to out/soak/results.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
dir="${DMGL_BUILD_DIR:-build}"
[ -f "$dir/build.ninja" ] || cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$dir" -j"$(nproc)" --target dmgl-soak
mkdir -p out/soak
DMGL_LOG=warn "$dir/tools/soak/dmgl-soak" --csv out/soak/results.csv "$@"
