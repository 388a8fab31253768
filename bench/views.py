#!/usr/bin/python3
"""Format 1.1's views and buffers, measured (issue 15). Every figure is a ratio against a baseline
run in the same command, on one `trompe serve --workers 1 --response-cache 0`:

1. N views of one scene (a turntable, N = 1, 4, 16) in one request, against
   - the model: N × (one view's draw + readback + encode) + one preparation (parse + upload),
     from the Server-Timing of the same scene with one view (goal: ≤ 1.1×), and
   - N separate one-view requests over HTTP (wall time);
   for the house and for a 65,536-triangle OBJ mesh file.
2. The extra-buffer pass at 512² (S1 with buffers depth, normal, object_id) against the colour
   pass: the draw stage's growth over S1's draw (goal: ≤ 0.5×), and the images' readback and encode.
3. S1 itself against a previous build (--previous BINARY: the build before format 1.1, or before a change), alternating requests on two
   servers: a scene that asks for nothing new must pay nothing new.

usage: bench/views.py [--reps 15] [--previous /tmp/prev/build/trompe]
"""
import argparse, http.client, json, math, os, re, statistics, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import ROOT, Server  # noqa: E402

STAGES = ("parse", "upload", "draw", "readback", "encode")


def post(port, scene, accept="application/json"):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    body = json.dumps(scene).encode()
    t = time.perf_counter()
    c.request("POST", "/v1/render", body, {"Content-Type": "application/json", "Accept": accept})
    r = c.getresponse()
    data = r.read()
    wall = (time.perf_counter() - t) * 1000
    if r.status != 200:
        raise SystemExit(f"render failed: {r.status} {data[:300]!r}")
    stages = dict((k, float(v)) for k, v in re.findall(r"(\w+);dur=([\d.]+)", r.getheader("Server-Timing", "")))
    return wall, stages


def median_of(port, scene, reps, accept="application/json"):
    post(port, scene, accept)  # the first compiles its programs and fills the worker's caches
    runs = [post(port, scene, accept) for _ in range(reps)]
    wall = statistics.median(w for w, _ in runs)
    stages = {k: statistics.median(s.get(k, 0) for _, s in runs) for k in STAGES}
    return wall, stages


def turntable(n, radius=4.0, height=1.5):
    return [{"name": f"a{k}", "camera": {"eye": [round(radius * math.sin(2 * math.pi * k / n), 6), height,
                                                  round(radius * math.cos(2 * math.pi * k / n), 6)], "target": [0, 0.3, 0]}} for k in range(n)]


def sphere_obj(slices=256, stacks=128):
    """A UV sphere as OBJ text: slices × stacks quads, 2 × slices × (stacks − 1) = 65,024 + caps ≈ 65,536 triangles."""
    lines, index = [], {}
    for j in range(stacks + 1):
        for i in range(slices):
            t, p = math.pi * j / stacks, 2 * math.pi * i / slices
            lines.append(f"v {math.sin(t) * math.cos(p):.6f} {math.cos(t):.6f} {math.sin(t) * math.sin(p):.6f}")
    faces = 0
    for j in range(stacks):
        for i in range(slices):
            a, b = j * slices + i + 1, j * slices + (i + 1) % slices + 1
            c, d = a + slices, b + slices
            lines.append(f"f {a} {c} {d}")
            lines.append(f"f {a} {d} {b}")
            faces += 2
    return "\n".join(lines) + "\n", faces


def subjects():
    house = {"version": 1, "output": {"width": 512, "height": 512},
             "materials": {"wall": {"diffuse": [0.8, 0.7, 0.5], "specular": [0.3, 0.3, 0.3]}},
             "meshes": {"h": {"primitive": "house"}, "ground": {"primitive": "plane", "size": 6}},
             "objects": [{"mesh": "h", "material": "wall"}, {"mesh": "ground", "transform": {"translate": [0, -1, 0]}}]}
    obj, faces = sphere_obj()
    mesh = {"version": 1, "output": {"width": 512, "height": 512},
            "materials": {"m": {"diffuse": [0.3, 0.5, 0.8], "specular": [1, 1, 1], "shininess": 40}},
            "meshes": {"s": {"format": "obj", "data": obj}}, "objects": [{"mesh": "s", "material": "m"}]}
    return [("house", house), (f"OBJ, {faces} triangles", mesh)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=15)
    ap.add_argument("--previous", help="a previous build's trompe binary (before format 1.1, or before a change), for the S1 comparison")
    args = ap.parse_args()
    server = Server("--workers", "1", "--response-cache", "0")
    port = server.port
    try:
        print("# bench/views.py: one worker, response cache off; medians of", args.reps, "requests after one warm-up")
        print("\n## N views in one request (a turntable)\n")
        print("| subject | N | one request: worker ms | model: N × (draw+readback+encode) + prep | ratio (goal ≤ 1.1) | N separate requests: wall ms | one request: wall ms | speed-up |")
        print("|---|---|---|---|---|---|---|---|")
        for name, base in subjects():
            one = dict(base, camera=turntable(1)[0]["camera"])
            _, single = median_of(port, one, args.reps)
            per_view = single["draw"] + single["readback"] + single["encode"]
            prep = single["parse"] + single["upload"]
            for n in (1, 4, 16):
                scene = dict(base, version=1.1, views=turntable(n), output=dict(base["output"], buffers=["color"]))
                wall, stages = median_of(port, scene, max(3, args.reps // max(1, n // 4)))
                worker = sum(stages[k] for k in STAGES)
                model = n * per_view + prep
                separate = []
                for _ in range(3):
                    t = time.perf_counter()
                    for view in turntable(n):
                        post(port, dict(base, camera=view["camera"]), "image/png")
                    separate.append((time.perf_counter() - t) * 1000)
                sep = statistics.median(separate)
                print(f"| {name} | {n} | {worker:.1f} | {model:.1f} | {worker / model:.2f}× | {sep:.1f} | {wall:.1f} | {sep / wall:.2f}× |")
        print("\n## The extra-buffer pass at 512² (S1)\n")
        s1 = json.load(open(os.path.join(ROOT, "..", "shared", "bench", "s1.json")))
        _, colour = median_of(port, s1, args.reps * 2, "image/png")
        extra = json.loads(json.dumps(s1))
        extra.setdefault("output", {})["buffers"] = ["color", "depth", "normal", "object_id"]
        _, buffers = median_of(port, extra, args.reps * 2)
        pass_ms = buffers["draw"] - colour["draw"]
        ids = json.loads(json.dumps(s1))
        ids.setdefault("output", {})["buffers"] = ["color", "depth", "object_id"]
        _, no_normal = median_of(port, ids, args.reps * 2)
        print("| stage | S1, colour | S1 + depth, normal, object_id | growth |")
        print("|---|---|---|---|")
        for k in STAGES:
            print(f"| {k} | {colour[k]:.2f} ms | {buffers[k]:.2f} ms | {buffers[k] - colour[k]:+.2f} ms |")
        print(f"\nThe extra pass (draw growth) is {pass_ms:.2f} ms = {pass_ms / colour['draw']:.2f}× the colour pass's draw "
              f"({colour['draw']:.2f} ms; goal ≤ 0.5×); the three 16-bit images add {buffers['readback'] - colour['readback']:.2f} ms of "
              f"readback and {buffers['encode'] - colour['encode']:.2f} ms of encoding. Without the normal (depth and object_id): "
              f"{(no_normal['draw'] - colour['draw']) / colour['draw']:.2f}× the colour pass's draw.")
        if args.previous:
            print("\n## S1 against --previous (two fresh servers, alternating requests, same run)\n")
            print("| | this build | before | ratio |\n|---|---|---|---|")
            now_server = Server("--workers", "1", "--response-cache", "0")
            old = Server("--workers", "1", "--response-cache", "0", binary=args.previous)
            m = statistics.median
            try:
                def alternate(label):
                    post(now_server.port, s1, "image/png"), post(old.port, s1, "image/png")
                    now, before, now_w, before_w = [], [], [], []
                    for _ in range(args.reps * 4):
                        w, st = post(now_server.port, s1, "image/png")
                        now.append(w), now_w.append(sum(st.get(k, 0) for k in STAGES))
                        w, st = post(old.port, s1, "image/png")
                        before.append(w), before_w.append(sum(st.get(k, 0) for k in STAGES))
                    print(f"| {label}: over HTTP (median ms) | {m(now):.2f} | {m(before):.2f} | {m(now) / m(before):.2f}× |")
                    print(f"| {label}: worker stages (median ms) | {m(now_w):.2f} | {m(before_w):.2f} | {m(now_w) / m(before_w):.2f}× |")
                alternate("S1")
                # One big job (the 65k-triangle OBJ, ~4 MB of text) in each worker, then S1 again.
                name, mesh = subjects()[1]
                for p in (now_server.port, old.port):
                    post(p, dict(mesh, camera=turntable(1)[0]["camera"]), "image/png")
                alternate("S1 after one OBJ render")
            finally:
                old.stop()
                now_server.stop()
    finally:
        server.stop()


if __name__ == "__main__":
    main()
