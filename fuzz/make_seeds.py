#!/usr/bin/env python3
"""Remake the seed corpora in fuzz/corpus/ (run from anywhere):
   python3 fuzz/make_seeds.py [path/to/suzanne.obj]
PNGs are written here, JPEGs by stb_image_write; the model seeds are a cut of
Suzanne (shared/models or assets/models) as OBJ, glTF with an embedded
buffer and GLB; the fluid_api seeds are call sequences in the decoding of
fuzz_fluid_api.c. Everything stays small (a few KB a file)."""
import base64, json, os, struct, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")

def out(target, name, data):
    os.makedirs(os.path.join(CORPUS, target), exist_ok=True)
    with open(os.path.join(CORPUS, target, name), "wb") as f:
        f.write(data)

def png(w, h, color_type, depth, rows, interlace=0):
    import zlib
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color_type, 0, 0, interlace)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

# JPEG seeds through stb_image_write (the stb DMGL links), by a small C
# program compiled here.
JPEG_C = r"""
#include <stb_image_write.h>
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv) {
    for (int k = 1; k + 4 < argc + 1; k += 5) {
        int w = atoi(argv[k + 1]), h = atoi(argv[k + 2]), c = atoi(argv[k + 3]), q = atoi(argv[k + 4]);
        unsigned char *p = malloc((size_t)w * h * c);
        for (int i = 0; i < w * h * c; ++i) p[i] = (unsigned char)(i * 37 + (i / c) * 11);
        if (!stbi_write_jpg(argv[k], w, h, c, p, q)) return 1;
        free(p);
    }
    return 0;
}
"""

def images():
    d = os.path.join(CORPUS, "image")
    os.makedirs(d, exist_ok=True)
    ramp = lambda n, k=1: bytes((i * k * 37) & 255 for i in range(n))
    seeds = {"rgb_4x4.png": png(4, 4, 2, 8, [ramp(12, j + 1) for j in range(4)]),
             "rgba_2x2.png": png(2, 2, 6, 8, [ramp(8), ramp(8, 3)]),
             "grey_3x5.png": png(3, 5, 0, 8, [ramp(3, j + 1) for j in range(5)]),
             "grey_alpha_4x2.png": png(4, 2, 4, 8, [ramp(8), ramp(8, 5)]),
             "grey_1bit_8x2.png": png(8, 2, 0, 1, [b"\xa5", b"\x5a"]),
             "rgb16_2x2.png": png(2, 2, 2, 16, [ramp(12), ramp(12, 7)]),
             "interlaced_9x9.png": png(9, 9, 2, 8, [ramp(27, j + 1) for j in range(9)], interlace=1),
             "rgb_1x1.png": png(1, 1, 2, 8, [b"\x00\x00\xff"])}
    for name, data in seeds.items():
        out("image", name, data)
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        src, exe = os.path.join(tmp, "jpeg.c"), os.path.join(tmp, "jpeg")
        open(src, "w").write(JPEG_C)
        flags = subprocess.run(["pkg-config", "--cflags", "--libs", "stb"], capture_output=True, text=True).stdout.split()
        subprocess.run(["cc", src, "-o", exe] + flags + ["-lm"], check=True)
        subprocess.run([exe, os.path.join(d, "rgb_8x8.jpg"), "8", "8", "3", "80",
                        os.path.join(d, "grey_16x16.jpg"), "16", "16", "1", "50",
                        os.path.join(d, "rgb_17x9.jpg"), "17", "9", "3", "95"], check=True)

def suzanne_cut(path, faces_wanted):
    v, vn, faces = [], [], []
    for line in open(path):
        p = line.split()
        if not p: continue
        if p[0] == "v": v.append(tuple(map(float, p[1:4])))
        elif p[0] == "vn": vn.append(tuple(map(float, p[1:4])))
        elif p[0] == "f" and len(faces) < faces_wanted:
            faces.append([tuple(int(x) if x else 0 for x in c.split("/")) for c in p[1:]])
    # keep only the vertices the faces use, renumbered
    used = sorted({c[0] for f in faces for c in f})
    remap = {old: i for i, old in enumerate(used)}
    return [v[i - 1] for i in used], [vn[i - 1] for i in used], [[remap[c[0]] for c in f] for f in faces]

def models(obj_path):
    pos, nrm, faces = suzanne_cut(obj_path, 24)
    lines = ["# a cut of Suzanne (see NOTICE.md): quads and triangles, normals"]
    lines += ["v %.6f %.6f %.6f" % p for p in pos] + ["vn %.6f %.6f %.6f" % n for n in nrm]
    lines += ["f " + " ".join("%d//%d" % (i + 1, i + 1) for i in f) for f in faces]
    obj = ("\n".join(lines) + "\n").encode()
    out("obj", "suzanne_cut.obj", obj)
    out("assimp", "suzanne_cut.obj", obj)
    small = [b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
             b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
             b"f 1/1/1 2/2/1 3/3/1 4/4/1\n",
             b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf -4 -3 -2\nf -4 -2 -1\n# negative indices\n",
             b"o a\ng b\nusemtl m\ns 1\nv 0 0 0\nv 2 0 0\nv 0 2 0\nv 2 2 0\nf 1/1 2/2 3/3\nf 2 4 3\n",
             b"v 1e30 0 0\nv 0 1e-30 0\nv 0 0 3e38\nf 1 2 3\n"]
    for i, s in enumerate(small):
        out("obj", "small_%d.obj" % i, s)
        out("assimp", "small_%d.obj" % i, s)
    # glTF 2.0: positions, normals, triangle indices in one buffer
    tris = [t for f in faces for t in ([f[0], f[k], f[k + 1]] for k in range(1, len(f) - 1))]
    buf = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm)
    ioff = len(buf)
    buf += b"".join(struct.pack("<3H", *t) for t in tris)
    while len(buf) % 4: buf += b"\0"
    lo = [min(p[k] for p in pos) for k in range(3)]
    hi = [max(p[k] for p in pos) for k in range(3)]
    def gltf(uri):
        g = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
             "nodes": [{"mesh": 0, "translation": [0, 0.5, 0]}],
             "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
             "buffers": [{"byteLength": len(buf)} | ({"uri": uri} if uri else {})],
             "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * len(pos)},
                             {"buffer": 0, "byteOffset": 12 * len(pos), "byteLength": 12 * len(nrm)},
                             {"buffer": 0, "byteOffset": ioff, "byteLength": 6 * len(tris)}],
             "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
                           {"bufferView": 1, "componentType": 5126, "count": len(nrm), "type": "VEC3"},
                           {"bufferView": 2, "componentType": 5123, "count": 3 * len(tris), "type": "SCALAR"}]}
        return json.dumps(g, separators=(",", ":")).encode()
    out("assimp", "suzanne_cut.gltf", gltf("data:application/octet-stream;base64," + base64.b64encode(buf).decode()))
    js = gltf(None)
    while len(js) % 4: js += b" "
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(buf))
    glb += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(buf), b"BIN\0") + buf
    out("assimp", "suzanne_cut.glb", glb)

# fluid_api: head byte (bit 7: fluid3d; low bits: the storage path), then
# operations (byte % 6 in 2D, % 5 in 3D: 0 splat, 1 step, 2 params,
# 3 inject mesh, 4 obstacles (2D) / write (3D), 5 write (2D)). Float bytes
# index the magnitude table (0x08 = 1, 0x09 = 2, 0x0b = 10, 0x06 = 0.1,
# 0x05 = 1e-3, 0x13 = 1e9, 0x02 = 1e-30, 0x10 = 65504, 0x18 = 3e38,
# 0x19 = Inf, 0x1a = NaN; +0x80 negative).
def fluid():
    splat2 = bytes([0, 120, 120, 0x09, 0x0b, 0x8b, 0x08, 0x08, 0x08, 0x08, 0x08])
    step = bytes([1, 0x06])
    seeds = {
        "f2_float_smoke": bytes([0]) + splat2 + step + step + splat2 + step,
        "f2_half_smoke": bytes([1]) + splat2 + step + step,
        "f2_fixed8_smoke": bytes([2]) + splat2 + step + step,
        "f2_es2_half": bytes([3]) + splat2 + step,
        "f2_es2_fixed8": bytes([4]) + splat2 + step,
        "f2_vorticity_fire": bytes([0, 2, 0, 0x09, 2, 6, 0x08, 0x08, 2, 1, 0x0b]) + splat2 + step + step,
        "f2_obstacle": bytes([0, 4, 4, 3, 2, 2, 0x0b, 0x00, 1]) + splat2 + step + step,
        "f2_mesh": bytes([0, 3, 0x05, 0x05, 120, 120, 0x08, 0x00, 0x06]) + splat2 + step,
        "f2_extreme": bytes([0, 0, 120, 120, 0x02, 0x13, 0x13, 0x10, 0x10, 0x10, 0x18, 0x19]) + bytes([1, 0x13]) + step,
        "f2_write": bytes([0, 5, 3, 0x08, 0x0b]) + step,
        "f3_tex3d_float": bytes([0x80, 0, 120, 120, 120, 0x09, 0x0b, 0x8b, 0x08, 0x08, 0x08, 0x08]) + step + step,
        "f3_atlas_float": bytes([0x81, 0, 120, 120, 120, 0x09, 0x08, 0x08, 0x0b, 0x08, 0x08, 0x08]) + step,
        "f3_tex3d_half": bytes([0x82, 0, 120, 120, 120, 0x09, 0x0b, 0x8b, 0x08, 0x08, 0x08, 0x08]) + step,
        "f3_es2_atlas_half": bytes([0x83, 0, 120, 120, 120, 0x09, 0x0b, 0x8b, 0x08, 0x08, 0x08, 0x08]) + step,
        "f3_mesh": bytes([0x80, 3, 60, 60, 60, 140, 120, 100, 0x09, 0x06]) + step,
        "f3_fire": bytes([0x80, 2, 6, 0x09, 0x08, 0, 120, 120, 120, 0x09, 0x00, 0x08, 0x08, 0x08, 0x0b, 0x08]) + step + step,
    }
    for name, data in seeds.items():
        out("fluid_api", name, data)

if __name__ == "__main__":
    root = os.path.dirname(HERE)
    obj = sys.argv[1] if len(sys.argv) > 1 else next(
        (p for p in (os.path.join(root, "assets/models/suzanne.obj"), os.path.join(root, "../shared/models/suzanne.obj"))
         if os.path.exists(p)), None)
    images()
    if obj: models(obj)
    else: print("no suzanne.obj found: model seeds not remade")
    fluid()
