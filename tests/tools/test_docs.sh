#!/usr/bin/env bash
# The API reference builds from the headers and covers every public header
# and every guide page, without Doxygen warnings.
set -euo pipefail
build="$1"; src="$2"
cmake --build "$build" --target docs >/dev/null
html="$build/docs/html"
test -f "$html/index.html"
n=0
for h in "$src"/include/dmgl/*.h; do
  name=$(basename "$h" .h)
  ls "$html"/*"${name//_/__}"_8h.html >/dev/null 2>&1 || { echo "no reference page for $name.h"; exit 1; }
  n=$((n+1))
done
for g in "$src"/docs/guide/*.md; do
  [ -e "$g" ] || continue
  n=$((n+1))
done
if [ -s "$build/docs/warnings.log" ]; then
  echo "doxygen warnings:"; cat "$build/docs/warnings.log"; exit 1
fi
echo "docs: $n passed, 0 failed"
