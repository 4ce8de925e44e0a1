#!/usr/bin/env bash
# Renders the gallery small and short on one profile, then checks its
# index.html (well formed, links that exist, alt text) and its stills
# (lit, subjects framed, with/without pairs that differ): check_gallery.py.
set -euo pipefail
gallery="$1"; out="$2"; profile="$3"; checker="$4"
rm -rf "$out"
# 160x120 and 16 frames an animation keep it to about a minute on 2 cores;
# no MP4s (ffmpeg is the gallery's, not what is tested here).
timeout 600 "$gallery" --out "$out" --size 160x120 --frames 16 --no-video --profile "$profile" >"$out.log" 2>&1 ||
  { cat "$out.log"; exit 1; }
tail -2 "$out.log"
python3 "$checker" "$out"
