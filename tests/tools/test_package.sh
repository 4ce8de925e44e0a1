#!/usr/bin/env bash
# Install DMGL into a temporary prefix, then build and run a program against
# it twice: with CMake's find_package(dmgl) and with pkg-config.
set -euo pipefail
build_dir="$1"; src_dir="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
test -f "$work/prefix/include/dmgl/dmgl.h"
ls "$work"/prefix/lib*/libdmgl.so* >/dev/null
ls "$work"/prefix/lib*/libdmgl.a >/dev/null
cmake -S "$src_dir/package" -B "$work/cmake-app" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/cmake-app" >/dev/null
test -f "$work/prefix/share/dmgl/models/suzanne.obj"
test -f "$work/prefix/share/dmgl/NOTICE.md"
LD_LIBRARY_PATH="$(echo "$work"/prefix/lib*)" "$work/cmake-app/outside_app" "$work/prefix"
export PKG_CONFIG_PATH="$(echo "$work"/prefix/lib*)/pkgconfig"
cc -std=c11 -o "$work/pc-app" "$src_dir/outside_app.c" $(pkg-config --cflags --libs dmgl)
LD_LIBRARY_PATH="$(echo "$work"/prefix/lib*)" "$work/pc-app" "$work/prefix"
# static linking through pkg-config's private requirements
cc -std=c11 -o "$work/pc-app-static" "$src_dir/outside_app.c" $(pkg-config --cflags dmgl) \
   "$(echo "$work"/prefix/lib*)/libdmgl.a" $(pkg-config --libs --static dmgl | sed 's/-ldmgl//')
"$work/pc-app-static"
echo "package: 3 passed, 0 failed"
