#!/usr/bin/python3
"""A turntable of any scene in one request (format 1.1 views), Python's standard library alone.

    clients/examples/turntable.py examples/house.json -n 8 -o turn/ [--buffers color,depth] [--url http://127.0.0.1:8080]

The scene's camera (or its first view's) is turned around the vertical axis through its target,
N times, keeping its distance and height; the service renders every view with one preparation
(meshes, textures and programs once) and answers multipart/mixed, read here by the `email`
package. Writes DIR/<name>.<view>.<buffer>.png for every view and buffer, and prints one line per
image. Exit status: 0, or 1 with the service's problem (its JSON Pointer included) on stderr.
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from trompe_client import Client, TrompeError  # noqa: E402


def turntable(camera, n):
    """N cameras around the y axis through the target, starting at the given eye."""
    eye, target = camera.get("eye", [0, 0, 5]), camera.get("target", [0, 0, 0])
    dx, dz = eye[0] - target[0], eye[2] - target[2]
    radius, start = math.hypot(dx, dz), math.atan2(dx, dz)
    views = []
    for k in range(n):
        a = start + 2 * math.pi * k / n
        turned = dict(camera, eye=[target[0] + radius * math.sin(a), eye[1], target[2] + radius * math.cos(a)])
        views.append({"name": f"turn{k:02d}", "camera": turned})
    return views


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("-n", type=int, default=8, help="views, 1 to 64 (default 8)")
    ap.add_argument("-o", "--out", default="turntable", help="the folder to write to (created)")
    ap.add_argument("--buffers", default="color", help="comma-separated: color, depth, normal, object_id")
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    args = ap.parse_args()
    with open(args.scene) as f:
        scene = json.load(f)
    camera = scene.pop("camera", None) or (scene.get("views") or [{"camera": {}}])[0]["camera"]
    scene["views"] = turntable(camera, args.n)
    scene.setdefault("output", {})["buffers"] = args.buffers.split(",")
    try:
        views = Client(args.url).render_views(scene)
    except TrompeError as e:
        print(f"turntable: {e}", file=sys.stderr)
        return 1
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(args.scene))[0]
    for name, view in views.items():
        for buffer, png in view["images"].items():
            path = os.path.join(args.out, f"{stem}.{name}.{buffer}.png")
            with open(path, "wb") as f:
                f.write(png)
            print(path, len(png), "bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
