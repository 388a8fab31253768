#!/usr/bin/env python3
"""Seed corpora for the fuzz harnesses, from the examples and the goldens: seeds.py OUT_DIR.

Writes OUT_DIR/<harness>/<name> for every harness in fuzz/ (standard library only)."""
import base64, json, os, re, struct, sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
out = sys.argv[1]


def write(harness, name, data):
    os.makedirs(os.path.join(out, harness), exist_ok=True)
    with open(os.path.join(out, harness, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


examples = sorted(f for f in os.listdir(os.path.join(root, "examples")) if f.endswith(".json"))
goldens = sorted(f for f in os.listdir(os.path.join(root, "tests", "goldens")) if f.endswith(".png"))
small_png = min((open(os.path.join(root, "tests", "goldens", g), "rb").read() for g in goldens), key=len)
for name in examples:
    text = open(os.path.join(root, "examples", name), "rb").read()
    write("fuzz_scene_parser", name, text)
    body = text
    write("fuzz_http", name + ".post", b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nAccept: application/json\r\n"
          b"Content-Length: " + str(len(body)).encode() + b"\r\n\r\n" + body)
    scene = json.loads(text)
    compare = {"expected": scene, "actual": "data:image/png;base64," + base64.b64encode(small_png).decode(), "metrics": ["psnr", "ssim"], "mask": True}
    write("fuzz_compare_request", name, json.dumps(compare))
    # Embedded mesh files and images, for the importers and decoders.
    for key, mesh in scene.get("meshes", {}).items():
        if "format" in mesh:
            data = mesh["data"]
            raw = base64.b64decode(data.split(",", 1)[1]) if data.startswith("data:") else data.encode()
            tag = {"obj": 0, "gltf": 1, "ply": 2, "stl": 3}[mesh["format"]]
            write("fuzz_mesh_import", name + "." + key, bytes([tag]) + raw)
    for m in re.finditer(rb"data:image/(png|jpeg);base64,([A-Za-z0-9+/=]+)", text):
        write("fuzz_image_decode", name + "." + str(m.start()), base64.b64decode(m.group(2)))
write("fuzz_compare_request", "pngs", json.dumps({"expected": "data:image/png;base64," + base64.b64encode(small_png).decode(),
                                                  "actual": "data:image/png;base64," + base64.b64encode(small_png).decode(), "heatmap": True}))
write("fuzz_compare_request", "verdict", json.dumps({"expected": "data:image/png;base64," + base64.b64encode(small_png).decode(),
                                                     "actual": "data:image/png;base64," + base64.b64encode(small_png).decode(),
                                                     "pass": {"psnr": {"min": 35}, "pixels_over_fraction": {"max": 0.01}, "ssim": {"min": 0.9, "max": 1}}}))
write("fuzz_image_decode", "golden.png", small_png)
uri = "data:image/png;base64," + base64.b64encode(small_png).decode()
write("fuzz_compare_request", "class", json.dumps({"expected": {"version": 1, "output": {"width": 8, "height": 8},
                                                               "meshes": {"b": {"primitive": "sphere"}},
                                                               "objects": [{"name": "ball", "mesh": "b"}, {"mesh": "b"}]},
                                                  "actual": [uri, {"id": "bo", "png": uri}, {"id": "cy", "png": "data:image/png;base64,AAAA"}],
                                                  "objects": True, "legend": True, "heatmap": True,
                                                  "mask": {"objects": ["ball", 1]}, "pass": {"psnr": {"min": 35}}}))
write("fuzz_compare_request", "mask-png", json.dumps({"expected": uri, "actual": [uri], "mask": uri}))
for path in ["/healthz", "/readyz", "/metrics", "/v1/schema", "/v1/examples", "/v1/examples/house", "/nope"]:
    write("fuzz_http", "get" + path.replace("/", "_"), "GET " + path + " HTTP/1.1\r\nHost: x\r\nOrigin: https://a.example\r\n\r\n")
write("fuzz_http", "pipelined", "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\nHEAD /readyz HTTP/1.1\r\nHost: x\r\n\r\nOPTIONS /v1/render HTTP/1.1\r\nHost: x\r\n"
      "Origin: https://a.example\r\nAccess-Control-Request-Method: POST\r\n\r\nDELETE /v1/render HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
write("fuzz_http", "chunked", "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
      "4\r\n{\"ve\r\n10;ext=1\r\nrsion\":1,\"meshe\r\n0\r\nX-Trailer: a\r\n\r\n")
write("fuzz_http", "expect", "POST /v1/compare HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nExpect: 100-continue\r\nContent-Length: 2\r\n\r\n{}")
# Small mesh files of every format.
write("fuzz_mesh_import", "tri.obj", b"\x00v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n")
write("fuzz_mesh_import", "tri.ply", b"\x02ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      b"element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
write("fuzz_mesh_import", "tri-binary.ply", b"\x02ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) +
      struct.pack("<B3i", 3, 0, 1, 2))
write("fuzz_mesh_import", "tri.stl", b"\x03solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
write("fuzz_mesh_import", "tri-binary.stl", b"\x03" + b"\0" * 80 + struct.pack("<I", 1) + struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0))
# Format 1.2's fields, refused (422) until each lands: the parser's paths for them, from the day the
# contract named them; every one in one scene, and each alone.
format_one_two = {
    "version": 1.2, "output": {"bit_depth": 16, "buffers": ["color", "uv"]},
    "environment": {"texture": "sky", "background": True},
    "lights": [{"type": "point", "position": [2, 3, 4], "shadows": True}],
    "materials": {"m": {"alpha_mode": "blend", "opacity": 0.5, "alpha_cutoff": 0.5, "normal_texture": "n", "normal_scale": 1,
                        "environment": {"texture": "sky", "reflectivity": 0.5, "mode": "refract", "ior": 1.5}}},
    "textures": {"sky": {"source": {"cube": {f: {"checker": {"size": [8, 8]}} for f in ["+x", "-x", "+y", "-y", "+z", "-z"]}}},
                 "n": {"source": {"uv_grid": {"size": [8, 8]}}}},
    "meshes": {"b": {"primitive": "cube"}},
    "objects": [{"mesh": "b", "material": "m", "cast_shadows": False, "receive_shadows": False,
                 "instances": [{"translate": [0, 0, 0]}, {"translate": [1, 0, 0]}]}],
}
write("fuzz_scene_parser", "format-1.2-all", json.dumps(format_one_two))
for key in ["environment", "output", "lights", "materials", "objects"]:
    alone = {"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}], key: format_one_two[key]}
    write("fuzz_scene_parser", "format-1.2-" + key, json.dumps(alone))
# Format 1.2's instances, which the parser streams (protocol/JsonReader.h, InstanceStream): every
# form, then one element the stream gives up on (the text is parsed again), then one nested oddly.
forms = [{"translate": [1, 2, 3]}, {"scale": 2}, {"rotate": {"axis": [0, 1, 0], "angle": 30}, "scale": [1, -1, 1]},
         {"rotate": {"quaternion": [0, 0, 0, 1]}}, {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 4, 5, 6, 1]}, {}]
for name, instances in [("instances-forms", forms), ("instances-bad-last", forms + [{"translate": [1, 2]}]),
                        ("instances-nested", forms + [[{"translate": [1, 2, 3]}]]), ("instances-scalar", [{"translate": [0, 0, 0]}, 7])]:
    write("fuzz_scene_parser", name, json.dumps({"version": 1.2, "meshes": {"b": {"primitive": "cube"}},
                                                 "objects": [{"mesh": "b"}, {"mesh": "b", "instances": instances}]}))
# Bodies complete with their header: Content-Length 0, and no length at all (RFC 9112's empty body).
write("fuzz_http", "empty-body", "POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 0\r\n\r\n"
      "POST /v1/compare HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\r\nGET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
