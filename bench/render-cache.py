#!/usr/bin/python3
"""bench/render-cache.py [--views N] [--rounds R]: what the workers' mesh and texture caches save on
a grader's or a turntable's workload: one textured scene (examples/mesh-textures.json: mesh files
with image textures) and a 65k-triangle sphere, each seen from N cameras (so every body differs
and the response cache never answers), against two servers started in the same run, one with
--render-cache 0. Prints the median latency per request of each, and the ratio."""
import argparse, copy, http.client, json, math, os, statistics, time

from benchlib import ROOT, Server



def turntable(scene, views):
    bodies = []
    for k in range(views):
        s = copy.deepcopy(scene)
        a = 2 * math.pi * k / views
        cam = s.setdefault("camera", {})
        r = 5.0
        cam["eye"] = [r * math.sin(a), 1.5, r * math.cos(a)]
        cam["target"] = [0, 0, 0]
        bodies.append(json.dumps(s).encode())
    return bodies


def timed(port, bodies, rounds):
    c = http.client.HTTPConnection("127.0.0.1", port)
    times = []
    for r in range(rounds + 1):
        for b in bodies:
            t = time.perf_counter()
            c.request("POST", "/v1/render", b, {"Content-Type": "application/json"})
            resp = c.getresponse()
            resp.read()
            if resp.status != 200:
                raise SystemExit(f"status {resp.status}")
            if r > 0:  # round 0 warms the worker's programs (and, where on, its caches)
                times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--views", type=int, default=12)
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args()
    textured = json.load(open(os.path.join(ROOT, "examples", "mesh-textures.json")))
    sphere = {"version": 1, "output": {"width": 512, "height": 512}, "meshes": {"s": {"primitive": "sphere", "slices": 256, "stacks": 128}},
              "materials": {"m": {"diffuse": [0.8, 0.4, 0.3], "specular": [1, 1, 1], "shininess": 40}}, "objects": [{"mesh": "s", "material": "m"}]}
    workloads = [("mesh-textures.json, 12 cameras", turntable(textured, args.views)), ("65k-triangle sphere, 12 cameras", turntable(sphere, args.views))]
    common = ("--workers", "1", "--response-cache", "0")
    servers = {"cached": Server(*common), "no cache": Server(*common, "--render-cache", "0")}
    try:
        print(f"{'workload':36} {'cached ms':>10} {'no cache ms':>12} {'ratio':>7}")
        for name, bodies in workloads:
            on = timed(servers["cached"].port, bodies, args.rounds)
            off = timed(servers["no cache"].port, bodies, args.rounds)
            print(f"{name:36} {on:10.2f} {off:12.2f} {on / off:7.2f}")
    finally:
        for server in servers.values():
            server.stop()


if __name__ == "__main__":
    main()
