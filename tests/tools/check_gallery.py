#!/usr/bin/env python3
"""Checks a dmgl-gallery output folder: index.html is well formed, links only
files that exist and gives every image alt text; stats.tsv shows every still
lit (no near-black images) and every subject framed (not cut by the frame,
not tiny), and every with/without pair differs where the effect is.

usage: check_gallery.py DIR
"""
import csv
import html.parser
import os
import sys

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}

# Mean luminance (0..255, Rec. 601) every still must lie in: the old
# projector_dark_room averaged 8/255, bump_suzanne 33 (backlit).
LUMA_MIN, LUMA_MAX = 20.0, 235.0
# ... except: the shear-warp stages are panels of intermediate images on
# black by design (measured 19.1).
LUMA_MIN_OF = {"volume_shear_warp_stages": 15.0}

# Scenes whose subject stands on a plain background: its box (pixels more
# than 24/255 from the border's commonest colour) must not touch the frame
# edge and must cover at least this fraction of the frame's area.
SUBJECT_MIN_BOX = 0.12
SUBJECT_SCENES = {
    "lit_suzanne", "projector_suzanne", "envmap_static_cube", "envmap_sphere_map", "bump_suzanne",
    "fog_suzanne_scene",
}
# Scenes with a background of their own (sky, room, floor): the box of the
# pixels the effect changes (still against the frame without the effect)
# must not touch these edges (l, r, t, b), so the effect's subject is whole.
EFFECT_EDGES = {
    "envmap_static_cube": "lrtb",
    "envmap_static_cube_sky": "lrtb",
    "envmap_latlong_sphere": "lrtb",
    "envmap_sphere_map": "lrtb",
    "envmap_dynamic_cube": "lrtb",
    "projector_suzanne": "lrtb",
    "bump_suzanne": "lrtb",
}
# Every pair: the effect changes at least this fraction of the pixels.
EFFECT_MIN_COVERAGE = 0.005


class Checker(html.parser.HTMLParser):
    def __init__(self, folder):
        super().__init__(convert_charrefs=True)
        self.folder = folder
        self.stack = []
        self.errors = []
        self.images = 0
        self.links = 0
        self.headings = 0
        self.text = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))
        if tag == "img":
            self.images += 1
            if not (a.get("alt") or "").strip():
                self.errors.append("img %s at line %d has no alt text" % (a.get("src"), self.getpos()[0]))
            self.check_file(a.get("src"), "img src")
        if tag == "a" and "href" in a and not a["href"].startswith("#"):
            self.links += 1
            self.check_file(a["href"], "link")
        if tag == "h2":
            self.headings += 1

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID and self.stack and self.stack[-1][0] == tag:
            self.stack.pop()

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append("</%s> at line %d does not close %s" % (tag, self.getpos()[0],
                                                                       self.stack[-1] if self.stack else "anything"))
            return
        self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)

    def check_file(self, path, what):
        if not path:
            self.errors.append("%s without a target at line %d" % (what, self.getpos()[0]))
        elif "://" in path or path.startswith("/"):
            self.errors.append("%s %s is not a file beside index.html" % (what, path))
        elif not os.path.isfile(os.path.join(self.folder, path)):
            self.errors.append("%s %s does not exist" % (what, path))


def main():
    folder = sys.argv[1]
    failures = []
    passed = 0
    with open(os.path.join(folder, "index.html"), encoding="utf-8") as f:
        doc = f.read()
    c = Checker(folder)
    c.feed(doc)
    c.close()
    failures += c.errors
    if c.stack:
        failures.append("unclosed elements at the end: %s" % c.stack)
    text = " ".join(c.text)
    rows = list(csv.DictReader(open(os.path.join(folder, "stats.tsv")), delimiter="\t"))
    profiles = {r["profile"] for r in rows}
    labels = {"es1": "OpenGL ES 1.1 (fixed function)", "es2": "OpenGL ES 2.0 profile (forced", "es3": "OpenGL ES 3."}
    for needed in ["commit ", "rendered "] + [labels[p] for p in sorted(profiles) if p in labels]:
        if needed not in text:
            failures.append("index.html does not say %r" % needed)
    if c.images == 0 or c.headings == 0:
        failures.append("index.html has %d images and %d group headings" % (c.images, c.headings))
    passed += 1

    stills = [r for r in rows if r["variant"] == "still"]
    if not stills:
        failures.append("stats.tsv lists no stills")
    for r in stills:
        key = "%s on %s" % (r["scene"], r["profile"])
        w, h = int(r["width"]), int(r["height"])
        luma = float(r["mean_luma"])
        passed += 1
        lo = LUMA_MIN_OF.get(r["scene"], LUMA_MIN)
        if not lo <= luma <= LUMA_MAX:
            failures.append("%s: mean luminance %.1f outside [%g, %g]" % (key, luma, lo, LUMA_MAX))
        if r["scene"] in SUBJECT_SCENES:
            x0, y0, x1, y1 = (int(r[k]) for k in ("x0", "y0", "x1", "y1"))
            box = max(0, x1 - x0 + 1) * max(0, y1 - y0 + 1) / float(w * h)
            if x0 <= 0 or y0 <= 0 or x1 >= w - 1 or y1 >= h - 1:
                failures.append("%s: the subject (box %d,%d..%d,%d) touches the frame's edge" % (key, x0, y0, x1, y1))
            if box < SUBJECT_MIN_BOX:
                failures.append("%s: the subject's box covers %.3f of the frame (< %g)" % (key, box, SUBJECT_MIN_BOX))
    for r in (r for r in rows if r["variant"] == "effect"):
        key = "%s on %s" % (r["scene"], r["profile"])
        w, h = int(r["width"]), int(r["height"])
        passed += 1
        if float(r["coverage"]) < EFFECT_MIN_COVERAGE:
            failures.append("%s: the effect changes %.4f of the pixels (< %g): with and without look alike" %
                            (key, float(r["coverage"]), EFFECT_MIN_COVERAGE))
        edges = EFFECT_EDGES.get(r["scene"], "")
        x0, y0, x1, y1 = (int(r[k]) for k in ("x0", "y0", "x1", "y1"))
        touched = ("l" if x0 <= 0 else "") + ("r" if x1 >= w - 1 else "") + ("t" if y0 <= 0 else "") + \
                  ("b" if y1 >= h - 1 else "")
        bad = "".join(e for e in touched if e in edges)
        if bad:
            failures.append("%s: the effect's box %d,%d..%d,%d touches the frame's edge (%s)" % (key, x0, y0, x1, y1, bad))
    for f in failures:
        print("FAIL", f)
    print("gallery: %d checked, %d failures (%d images, %d links, %d groups)" %
          (passed, len(failures), c.images, c.links, c.headings))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
