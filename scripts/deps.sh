#!/usr/bin/env bash
# Install what DMGL needs to build and test on Debian 12 / Ubuntu (apt).
# Installs only what is missing; uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri   # EGL + OpenGL ES 1.1/2/3 (Mesa llvmpipe)
  libstb-dev                                            # image load/save
  libassimp-dev                                         # OBJ / glTF models (optional module)
  libglfw3-dev xvfb xauth xdotool                       # window contexts, the viewer and its test
  doxygen                                               # the API reference (cmake --build build --target docs)
  locales                                               # locale sources: the OBJ reader's decimal-comma test
  glslang-tools                                         # glslangValidator: test_glsl_validate (GLSL ES 1.00 / 3.00)
  clang libclang-rt-14-dev                              # clang builds and the libFuzzer targets (scripts/fuzz.sh)
)
# Optional: the build and the tests work without them; installed when the system has them.
optional=(libvolpack1-dev)                              # VolPack: the volume bench's peer (dmgl-bench --suite volume)
if [ "${DMGL_WITH_WEB:-1}" = "1" ]; then
  packages+=(emscripten nodejs chromium curl python3)  # web build and its browser test (DMGL_WITH_WEB=0 skips)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
for p in "${optional[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && continue
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$p" ||
    echo "optional $p not installed (the build works without it)"
done
