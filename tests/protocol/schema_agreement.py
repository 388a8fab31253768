#!/usr/bin/python3
"""The JSON Schema (protocol/scene.schema.json) and the parser (`trompe validate`) must agree.

Every case below, and every example scene, is judged by both; a disagreement fails the test.
Cases the schema cannot express (cross-references, array lengths, geometry) are the parser's
alone and are listed in NOT_IN_SCHEMA, where only the parser must reject them.
Usage: schema_agreement.py TROMPE SCHEMA EXAMPLES_DIR
"""
import json
import pathlib
import subprocess
import sys
import tempfile

from jsonschema import Draft202012Validator

BASE = {"version": 1, "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b"}]}


def scene(**top):
    s = json.loads(json.dumps(BASE))
    s.update(top)
    return s


def mesh(m):
    return {"version": 1, "meshes": {"b": m}, "objects": [{"mesh": "b"}]}


QUAD_OBJ = "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl paint\nf 1/1 2/2 3/3\n"
# A 1×1 PNG (the import copies its bytes; decoding is the renderer's).
ONE_PIXEL_PNG = "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC"


def textured(files, source=None, fmt="obj"):
    m = {"format": fmt, "data": QUAD_OBJ}
    if files is not None:
        m["files"] = files
    return {"version": 1, "meshes": {"b": m}, "objects": [{"mesh": "b", "material": "m"}], "materials": {"m": {"texture": "t"}},
            "textures": {"t": {"source": {"embedded": source or {"mesh": "b"}}}}}


def obj(**o):
    return {"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [dict(mesh="b", **o)]}


VIEWS = [{"name": "front", "camera": {"eye": [0, 0, 5]}}, {"name": "top.1", "camera": {"type": "orthographic", "eye": [0, 5, 0], "up": [0, 0, -1]}}]

VALID = [
    BASE,
    scene(version=1.1),
    scene(views=VIEWS, output={"buffers": ["object_id", "color", "depth", "normal"]}),
    scene(output={"buffers": ["depth"]}),
    scene(output={"width": 64, "height": 32, "samples": 4, "background": [0, 0, 0, 0], "channels": 3, "color_space": "srgb", "png_compression": "small"}),
    scene(camera={"type": "orthographic", "eye": [0, 0, 3], "height": 4, "near": -1, "far": "auto"}),
    scene(camera={"type": "perspective", "fov_y": 30, "near": 0.5, "far": 20}),
    scene(shading="gouraud", specular_model="blinn", separate_specular=False),
    scene(lights=[]),
    scene(lights=[{"type": "ambient", "color": [0.2, 0.2, 0.2]}, {"type": "directional", "direction": [0, -1, 0]},
                  {"type": "point", "position": [1, 2, 3], "attenuation": [1, 0.1, 0.01], "ambient": [0.1, 0, 0], "space": "view"},
                  {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff": 30, "exponent": 8, "enabled": False}]),
    scene(materials={"m": {"diffuse": [1, 0, 0], "ambient": [0.5, 0, 0], "specular": [1, 1, 1], "shininess": 0, "emission": [0, 0, 0.1],
                           "combine": "decal", "blend_color": [1, 1, 0], "vertex_colors": "ignore",
                           "toon": {"shadow": [0.1, 0, 0], "threshold": 0.4, "outline_width": 3}}}),
    mesh({"primitive": "cylinder", "radius": 0.5, "height": 3, "slices": 12, "caps": False}),
    mesh({"primitive": "cone", "slices": 5}),
    mesh({"primitive": "torus", "radius": 2, "tube": 0.5, "slices": 12, "stacks": 6}),
    mesh({"primitive": "plane", "size": 4, "subdivisions": 3, "compute_normals": True, "normal_weighting": "angle"}),
    mesh({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "uvs": [0, 0, 1, 0, 0, 1], "colors": [1, 0, 0, 0, 1, 0, 0, 0, 1]}),
    mesh({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, 1, 2], "normals": [0, 0, 1, 0, 0, 1, 0, 0, 1]}),
    obj(transform={"translate": [1, 2, 3], "rotate": {"axis": [0, 1, 0], "angle": 45}, "scale": [1, 2, 3]}),
    obj(transform={"rotate": {"quaternion": [0, 0, 0, 1]}, "scale": 2}),
    obj(transform={"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1]}),
    obj(name="roof_2.left-side"),
    obj(shading="normals", cull="back", visible=False, uv_mapping={"type": "box", "center": [0, 0, 0], "evaluate": "vertex", "scale": [2, 2]}),
    scene(**{"$schema": "urn:trompe:scene:1", "extras": {"anything": [1, 2]}}),
    scene(output={"width": 512.0}),
    scene(textures={"c": {"source": {"checker": {"size": [64, 64], "cells": [4, 4], "colors": [[1, 1, 1], [0, 0, 0]]}}, "wrap": {"s": "clamp", "t": "repeat"},
                          "filter": "nearest", "anisotropy": 8},
                    "t": {"source": {"texels": {"width": 1, "height": 1, "rgba8": [1, 2, 3, 4]}}, "wrap": "clamp_to_border", "border_color": [1, 0, 0, 1]}},
          materials={"m": {"texture": "c", "combine": "blend"}}),
    scene(textures={"g": {"source": {"uv_grid": {"size": [32, 32]}}}}),
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n", "p.png": ONE_PIXEL_PNG}),
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n", "p.png": ONE_PIXEL_PNG}, {"mesh": "b", "material": "paint"}),
    scene(version=1.2, lights=[{"type": "point", "position": [1, 2, 3], "shadows": True}, {"type": "directional", "direction": [0, -1, 0], "shadows": False},
                               {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff": 30, "shadows": True}],
          objects=[{"mesh": "b", "cast_shadows": False, "receive_shadows": True}]),
    scene(version=1.2, output={"bit_depth": 16, "buffers": ["color", "uv", "depth"]}),
    scene(output={"bit_depth": 8}),
    scene(version=1.2, objects=[{"mesh": "b", "instances": [{"translate": [0, 0, 0]}, {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1]},
                                                             {"rotate": {"quaternion": [0, 0, 0, 1]}, "scale": [1, -1, 1]}, {}]}]),
    scene(version=1.2, materials={"m": {"alpha_mode": "blend", "opacity": 0.5}, "k": {"alpha_mode": "mask", "alpha_cutoff": 0.1},
                                  "o": {"alpha_mode": "opaque", "alpha_cutoff": 0.9, "opacity": 0}}),
]

INVALID = [
    scene(version=1.3),
    scene(lights=[{"type": "ambient", "shadows": True}]),
    scene(lights=[{"type": "point", "position": [1, 2, 3], "shadows": 1}]),
    scene(objects=[{"mesh": "b", "cast_shadows": "yes"}]),
    scene(objects=[{"mesh": "b", "instances": []}]),
    scene(objects=[{"mesh": "b", "instances": [{"translate": [0, 0, 0]}], "transform": {"scale": 2}}]),
    scene(objects=[{"mesh": "b", "instances": [{"translate": [0, 0]}]}]),
    scene(objects=[{"mesh": "b", "instances": [{"spin": 1}]}]),
    scene(objects=[{"mesh": "b", "instances": {"translate": [0, 0, 0]}}]),
    scene(output={"bit_depth": 12}),
    scene(materials={"m": {"alpha_mode": "glass"}}),
    scene(materials={"m": {"opacity": 2}}),
    scene(materials={"m": {"alpha_cutoff": -1}}),
    scene(output={"bit_depth": "16"}),
    scene(views=[]),
    scene(views=VIEWS, camera={"eye": [0, 0, 3]}),
    scene(views=[{"name": "a"}]),
    scene(views=[{"camera": {}}]),
    scene(views=[{"name": "a b", "camera": {}}]),
    scene(views=[{"name": "a", "camera": {"fov_y": 0}}]),
    scene(views=[{"name": "a", "camera": {}, "extra": 1}]),
    scene(views=[{"name": f"v{i}", "camera": {}} for i in range(65)]),
    scene(output={"buffers": []}),
    scene(output={"buffers": ["uv", "uv"]}),
    scene(output={"buffers": ["depth", "depth"]}),
    scene(output={"buffers": "color"}),
    obj(name=""),
    obj(name="z" * 65),
    obj(name="a b"),
    obj(name=3),
    mesh({"primitive": "sphere", "radius": 1e31}),
    mesh({"primitive": "torus", "tube": 1e-31}),
    mesh({"positions": [0, 0, 0, 2e30, 0, 0, 0, 1, 0]}),
    scene(camera={"type": "orthographic", "height": 1e-31}),
    {"meshes": {}, "objects": []},
    scene(version=2),
    scene(colour=1),
    scene(output={"width": 0}),
    scene(output={"width": 8193}),
    scene(output={"width": 10.5}),
    scene(output={"samples": 2}),
    scene(output={"channels": 2}),
    scene(output={"background": [0, 0, 0]}),
    scene(output={"color_space": "rgb"}),
    scene(camera={"type": "fisheye"}),
    scene(camera={"type": "orthographic", "fov_y": 40}),
    scene(camera={"height": 3}),
    scene(camera={"fov_y": 180}),
    scene(camera={"near": "never"}),
    scene(shading="smooth"),
    scene(specular_model="cook-torrance"),
    scene(lights=[{"type": "point"}]),
    scene(lights=[{"type": "spot", "position": [0, 0, 0], "direction": [0, 0, 1]}]),
    scene(lights=[{"type": "ambient", "position": [0, 0, 0]}]),
    scene(lights=[{"type": "spot", "position": [0, 0, 0], "direction": [0, 0, 1], "cutoff": 95}]),
    scene(lights=[{"type": "point", "position": [0, 0, 0], "space": "screen"}]),
    scene(lights=[{"type": "ambient"}] * 17),
    scene(materials={"m": {"shininess": 2000}}),
    scene(materials={"m": {"diffuse": [2, 0, 0]}}),
    scene(materials={"m": {"combine": "add"}}),
    scene(materials={"m": {"toon": {"outline_width": 17}}}),
    mesh({"primitive": "teapot"}),
    mesh({"primitive": "sphere", "radius": 0}),
    mesh({"primitive": "sphere", "slices": 2}),
    mesh({"primitive": "sphere", "height": 2}),
    mesh({"primitive": "torus", "stacks": 2}),
    mesh({"primitive": "cube", "normal_weighting": "random"}),
    mesh({"normals": [0, 0, 1]}),
    obj(transform={"matrix": [1, 0, 0, 0], "scale": 2}),
    obj(transform={"rotate": {"axis": [0, 1, 0]}}),
    obj(cull="both"),
    obj(uv_mapping={"type": "spiral"}),
    obj(material=3),
    scene(views=[]),
    scene(textures={"t": {"source": {"uv_grid": {}}, "filter": "cubic"}}),
    scene(textures={"t": {"source": {"image": "file:///etc/passwd"}}}),
    scene(textures={"t": {"source": {"uv_grid": {}}, "anisotropy": 17}}),
    scene(textures={"t": {"wrap": "repeat"}}),
    textured({"q.mtl": 5}),
    textured({"": "x"}),
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n", "p.png": ONE_PIXEL_PNG}, {"mesh": "b", "uv": 1}),
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n", "p.png": ONE_PIXEL_PNG}, {"material": "paint"}),
    textured([]),
]

# The parser's alone: the schema accepts these.
NOT_IN_SCHEMA = [
    scene(views=[{"name": "a", "camera": {}}, {"name": "a", "camera": {}}]),  # unique view names
    {"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "name": "a"}, {"mesh": "b", "name": "a"}]},  # unique names
    obj(transform={"scale": [1, 1e-31, 1]}),  # |scale| in 1e-30..1e30: the schema has no absolute value
    obj(transform={"matrix": [1e-31, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}),
    scene(output={"width": 8192, "height": 8192}),
    scene(camera={"eye": [0, 0, 0], "target": [0, 0, 0]}),
    scene(camera={"eye": [0, 5, 0]}),
    scene(camera={"near": 5, "far": 1}),
    scene(lights=[{"type": "directional", "direction": [0, 0, 0]}]),
    scene(lights=[{"type": "point", "position": [0, 0, 0], "attenuation": [0, 0, 0]}]),
    {"version": 1, "meshes": {}, "objects": [{"mesh": "missing"}]},
    obj(material="missing"),
    mesh({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "indices": [0, 1, 5]}),
    mesh({"positions": [0, 0, 0, 1, 0, 0, 0, 1]}),
    mesh({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "normals": [0, 0, 0, 0, 0, 1, 0, 0, 1]}),
    obj(transform={"matrix": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}),
    obj(transform={"scale": [1, 0, 1]}),
    scene(textures={"t": {"source": {"texels": {"width": 2, "height": 2, "rgba8": [1, 2, 3]}}}}),
    scene(materials={"m": {"texture": "missing"}}),
    textured(None, {"mesh": "missing"}),
    textured({"p.png": ONE_PIXEL_PNG}, fmt="ply"),
    dict(mesh({"primitive": "cube"}), textures={"t": {"source": {"embedded": {"mesh": "b"}}}}),
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n"}),  # the image is not among the files
    textured({"q.mtl": "newmtl paint\nmap_Kd p.png\n", "p.png": ONE_PIXEL_PNG}, {"mesh": "b", "material": "wood"}),
]


def parser_verdicts(trompe, docs, workdir):
    """Validates every document in one `trompe validate` run (process start-up dominates)."""
    paths = []
    for i, doc in enumerate(docs):
        path = pathlib.Path(workdir) / f"case{i:03d}.json"
        path.write_text(json.dumps(doc))
        paths.append(str(path))
    r = subprocess.run([trompe, "validate", *paths] if len(paths) > 1 else [trompe, "validate", paths[0], paths[0]], capture_output=True)
    if r.returncode not in (0, 1):
        raise SystemExit(f"trompe validate failed: {r.stderr.decode()}")
    verdicts = {}
    for line in r.stdout.decode().splitlines():
        path, _, verdict = line.partition(": ")
        verdicts[path] = verdict
    messages = r.stderr.decode().splitlines()
    out = []
    for p in paths:
        mine = [m[len(p) + 1:].strip() for m in messages if m.startswith(p + ":")]
        pointers = ["" if m.startswith("(document): ") else m.split(": ", 1)[0] for m in mine if m.startswith(("/", "(document): "))]
        out.append((verdicts[p] == "valid", " | ".join(mine), pointers))
    return out


def pointer_of(error):
    return "".join("/" + str(k).replace("~", "~0").replace("/", "~1") for k in error.absolute_path)


def pointers_agree(parser_pointers, errors):
    """The parser's first problem lies at or below a place the schema also faults."""
    if not parser_pointers:
        return False
    first = parser_pointers[0]
    return any(first == q or first.startswith(q + "/") or q == "" for q in (pointer_of(e) for e in errors))


def main():
    trompe, schema_path, examples = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
    schema = json.loads(pathlib.Path(schema_path).read_text())
    Draft202012Validator.check_schema(schema)
    validator = Draft202012Validator(schema)
    cases = [(d, True, True) for d in VALID] + [(d, False, False) for d in INVALID] + [(d, True, False) for d in NOT_IN_SCHEMA]
    cases += [(json.loads(p.read_text()), True, True) for p in sorted(examples.glob("*.json"))]
    failed = 0
    with tempfile.TemporaryDirectory() as workdir:
        verdicts = parser_verdicts(trompe, [c[0] for c in cases], workdir)
    pointer_checks = 0
    for (doc, schema_ok, parser_ok), (accepted, message, pointers) in zip(cases, verdicts):
        errors = list(validator.iter_errors(doc))
        if not schema_ok and not parser_ok and errors and not accepted:
            # Both reject: they must also agree on where.
            pointer_checks += 1
            if not pointers_agree(pointers, errors):
                failed += 1
                print(f"POINTERS DISAGREE on {json.dumps(doc)[:200]}\n  schema at: {sorted({pointer_of(e) for e in errors})}\n  parser at: {pointers}")
            continue
        if (not errors) != schema_ok or accepted != parser_ok:
            failed += 1
            print(f"DISAGREE on {json.dumps(doc)[:200]}\n  schema: {'accepts' if not errors else errors[0].message[:200]}\n"
                  f"  parser: {'accepts' if accepted else message[:300]}\n  expected schema {'accepts' if schema_ok else 'rejects'},"
                  f" parser {'accepts' if parser_ok else 'rejects'}")
    print(f"{len(cases) - failed} passed, {failed} failed ({pointer_checks} rejections compared by pointer)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
