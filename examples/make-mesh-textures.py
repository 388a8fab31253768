#!/usr/bin/python3
"""Writes examples/mesh-textures.json: an OBJ crate (MTL and PNG in the mesh's files) and a .glb tile
with an embedded PNG, both built here from scratch (PNG via zlib, glb by hand)."""
import base64, json, struct, zlib

def png(w, h, px):  # px(x, y) -> (r, g, b), y = 0 the top row
    raw = b"".join(b"\0" + bytes(c for x in range(w) for c in px(x, y)) for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")

def crate(x, y):  # a wooden crate face: planks, a frame and a cross brace
    w = 32
    frame = x < 3 or x >= w - 3 or y < 3 or y >= w - 3
    brace = abs(x - y) < 2 or abs(x - (w - 1 - y)) < 2
    plank = (y // 8) % 2
    if frame or brace: return (120, 72, 30)
    return (196, 140, 70) if plank else (176, 122, 58)

def badge(x, y):  # an asymmetric "F" on blue, so flips would show
    f = (3 <= x <= 5 and 3 <= y <= 12) or (3 <= x <= 11 and 3 <= y <= 5) or (3 <= x <= 9 and 7 <= y <= 9)
    return (250, 220, 60) if f else (40, 70 + 8 * (y // 4), 170)

uri = lambda b, mime: "data:%s;base64,%s" % (mime, base64.b64encode(b).decode())

# OBJ cube with per-face uvs and an MTL naming crate.png.
cube_v = [(-1,-1,-1),(1,-1,-1),(1,1,-1),(-1,1,-1),(-1,-1,1),(1,-1,1),(1,1,1),(-1,1,1)]
faces = [(5,6,7,8),(2,1,4,3),(6,2,3,7),(1,5,8,4),(8,7,3,4),(1,2,6,5)]
obj = "mtllib crate.mtl\n" + "".join("v %g %g %g\n" % v for v in cube_v) + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl crate\n"
obj += "".join("f %d/1 %d/2 %d/3 %d/4\n" % f for f in faces)
mtl = "newmtl crate\nKd 1 1 1\nmap_Kd textures/crate.png\n"

# A .glb: a square pyramid-ish tile (two triangles) with the badge as baseColorTexture.
pos = [-1,-1,0, 1,-1,0, 1,1,0, -1,1,0]
uv = [0,1, 1,1, 1,0, 0,0]  # glTF: v down the image
idx = [0,1,2, 0,2,3]
img = png(16, 16, badge)
bin_ = b""; views = []
def add(b):
    global bin_
    views.append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(b)})
    bin_ += b + b"\0" * ((4 - len(b) % 4) % 4)
    return len(views) - 1
a0 = add(struct.pack("<12f", *pos)); a1 = add(struct.pack("<8f", *uv)); a2 = add(struct.pack("<6H", *idx)); iv = add(img)
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
       "materials": [{"name": "badge", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
       "textures": [{"source": 0}], "images": [{"bufferView": iv, "mimeType": "image/png"}],
       "accessors": [{"bufferView": a0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1,-1,0], "max": [1,1,0]},
                     {"bufferView": a1, "componentType": 5126, "count": 4, "type": "VEC2"},
                     {"bufferView": a2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
       "bufferViews": views, "buffers": [{"byteLength": len(bin_)}]}
js = json.dumps(doc).encode(); js += b" " * ((4 - len(js) % 4) % 4)
glb = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(bin_)) + struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_

scene = {
  "version": 1,
  "extras": {"about": "Textures carried by mesh files: an OBJ crate whose MTL (map_Kd textures/crate.png) and image come in the mesh's files, and a .glb tile whose baseColorTexture is a PNG in its BIN chunk (an asymmetric F: a flip would show). Each reaches the renderer by the same path as an image source."},
  "output": {"width": 400, "height": 220, "samples": 4, "background": [0.1, 0.1, 0.12, 1]},
  "camera": {"eye": [0.6, 2.6, 6.5], "target": [0.6, 0, 0]},
  "lights": [{"type": "ambient", "color": [0.25, 0.25, 0.25]}, {"type": "point", "position": [3, 5, 6]}],
  "materials": {"crate": {"diffuse": [1, 1, 1], "texture": "crate"},
                "badge": {"diffuse": [1, 1, 1], "specular": [0.4, 0.4, 0.4], "texture": "badge"}},
  "textures": {"crate": {"source": {"embedded": {"mesh": "crate"}}, "filter": "linear"},
               "badge": {"source": {"embedded": {"mesh": "tile", "material": "badge"}}, "filter": "nearest"}},
  "meshes": {"crate": {"format": "obj", "data": obj, "files": {"crate.mtl": mtl, "textures/crate.png": uri(png(32, 32, crate), "image/png")}, "crease_angle": 30},
             "tile": {"format": "gltf", "data": uri(glb, "model/gltf-binary")}},
  "objects": [{"mesh": "crate", "material": "crate", "transform": {"translate": [-1.2, 0, 0], "rotate": {"axis": [0, 1, 0], "angle": 30}, "scale": 0.9}},
              {"mesh": "tile", "material": "badge", "transform": {"translate": [2, 0, 0.5], "rotate": {"axis": [0, 1, 0], "angle": -20}}}]
}
import pathlib
json.dump(scene, open(pathlib.Path(__file__).with_name("mesh-textures.json"), "w"), indent=2)
