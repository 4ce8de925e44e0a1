#!/bin/sh
# Run one example on one profile and check its image. An example that needs
# a feature the profile lacks exits 0 without an image, and must then have
# printed a line "note: <the missing feature and why>".
# usage: run_example.sh EXAMPLE PROFILE OUT.png CHECK_EXAMPLE_IMAGE
exe=$1 profile=$2 png=$3 check=$4
rm -f "$png" "$png.log"
"$exe" "$profile" "$png" > "$png.log"
rc=$?
cat "$png.log"
[ "$rc" = 0 ] || { echo "FAIL: $exe exited with $rc"; exit 1; }
if [ -f "$png" ]; then
  exec "$check" "$png"
fi
grep -q '^note: ' "$png.log" && exit 0
echo "FAIL: $exe wrote no image and printed no note"
exit 1
