#!/usr/bin/python3
"""A class of generated students for trying a grader: N PNGs of one scene, each with a mistake.

    clients/examples/make_class.py examples/shading-modes.json -n 30 -o class/ [--url http://127.0.0.1:8080]

Student k renders the scene with mistake k mod 12 (the first is none): one object's shading
mode swapped for another (Phong done as Gouraud, Gouraud as flat, Phong as toon), the
specular term dropped, the shininess or the ambient light wrong (more so for later students),
the light moved (by an amount that grows with k), the image 2 pixels too narrow, or a file that
is not a PNG at all. The renders are Trompe's own, so each mistake is exactly the one named.
Writes DIR/student-NN.png and DIR/mistakes.json ({id: mistake}); standard library only.
"""
import argparse
import copy
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from trompe_client import Client  # noqa: E402


def with_shading(scene, old, new):
    """Every object whose shading mode (or the scene's) is `old` rendered in `new` instead."""
    for o in scene["objects"]:
        if o.get("shading", scene.get("shading", "phong")) == old:
            o["shading"] = new
    return f"{old} shading done as {new}"


def point_lights(scene):
    return [l for l in scene.setdefault("lights", [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                                                   {"type": "point", "position": [3, 3, 5]}]) if l["type"] in ("point", "spot")]


def mistake(scene, k):
    """Changes `scene` in place as student k's mistake; returns its description."""
    kind = k % 12
    step = 1 + k // 12  # how far a graded mistake goes, larger for later students
    if kind == 0:
        return "none"
    if kind == 1:
        return with_shading(scene, "phong", "gouraud")
    if kind == 2:
        return with_shading(scene, "gouraud", "flat")
    if kind == 3:
        return with_shading(scene, "phong", "toon")
    if kind == 4:
        for m in scene.get("materials", {}).values():
            m["specular"] = [0, 0, 0]
        return "no specular term"
    if kind == 5:
        for m in scene.get("materials", {}).values():
            m["shininess"] = max(1, m.get("shininess", 32) / (2 * step))
        return f"shininess divided by {2 * step}"
    if kind == 6:
        for l in scene["lights"] if "lights" in scene else []:
            if l["type"] == "ambient":
                l["color"] = [min(1, c * (1 + step)) for c in l["color"]]
        return f"ambient light ×{1 + step}"
    if kind in (7, 8, 9):
        for l in point_lights(scene):
            l["position"] = [l["position"][0] + 0.05 * step * (kind - 6), l["position"][1], l["position"][2]]
        return f"the light moved {0.05 * step * (kind - 6):.2f} along x"
    if kind == 10:
        scene["output"]["width"] -= 2
        return "the image 2 pixels too narrow"
    return "not a PNG"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("-n", type=int, default=30, help="students (default 30)")
    ap.add_argument("-o", "--out", default="class", help="the folder to write to (created)")
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    args = ap.parse_args()
    with open(args.scene, encoding="utf-8") as f:
        reference = json.load(f)
    trompe = Client(args.url)
    if not trompe.ready():
        sys.exit(f"make_class.py: no ready service at {args.url} (start one: build/trompe serve)")
    os.makedirs(args.out, exist_ok=True)
    mistakes = {}
    for k in range(args.n):
        name = f"student-{k + 1:02d}"
        scene = copy.deepcopy(reference)
        mistakes[name] = mistake(scene, k)
        path = os.path.join(args.out, name + ".png")
        with open(path, "wb") as f:
            f.write(b"GIF89a: not a PNG\n" if mistakes[name] == "not a PNG" else trompe.render(scene))
        print(f"{path}: {mistakes[name]}")
    with open(os.path.join(args.out, "mistakes.json"), "w", encoding="utf-8") as f:
        json.dump(mistakes, f, indent=1)


if __name__ == "__main__":
    main()
