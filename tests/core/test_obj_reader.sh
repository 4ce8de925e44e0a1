#!/bin/sh
# Build a de_DE.UTF-8 locale (decimal comma) into a private folder and run
# the OBJ reader test under it. usage: test_obj_reader.sh TEST OUTDIR
set -e
test_bin=$1
out=$2
mkdir -p "$out/locale"
if ! localedef -i de_DE -f UTF-8 "$out/locale/de_DE.UTF-8" >/dev/null 2>&1; then
  echo "cannot build the de_DE.UTF-8 locale (localedef and the locales package are needed: scripts/deps.sh)"
  exit 1
fi
LOCPATH="$out/locale" exec "$test_bin"
