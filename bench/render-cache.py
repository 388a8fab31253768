#!/usr/bin/python3
"""bench/render-cache.py [--views N] [--rounds R]: what the workers' mesh and texture caches save on
a grader's or a turntable's workload: one textured scene (examples/mesh-textures.json: mesh files
with image textures) and a 65k-triangle sphere, each seen from N cameras (so every body differs
and the response cache never answers), against two servers started in the same run, one with
--render-cache 0. Prints the median latency per request of each, and the ratio."""
import argparse, copy, http.client, json, math, os, socket, statistics, subprocess, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def serve(*flags):
    port = free_port()
    proc = subprocess.Popen([os.path.join(ROOT, "build", "trompe"), "serve", "--port", str(port), "--workers", "1", "--response-cache", "0", *flags],
                            stderr=subprocess.DEVNULL)
    for _ in range(300):
        try:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=2)
            c.request("GET", "/readyz")
            if c.getresponse().status == 200:
                return proc, port
        except OSError:
            pass
        time.sleep(0.05)
    raise SystemExit("no server")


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
    servers = {"cached": serve(), "no cache": serve("--render-cache", "0")}
    try:
        print(f"{'workload':36} {'cached ms':>10} {'no cache ms':>12} {'ratio':>7}")
        for name, bodies in workloads:
            on = timed(servers["cached"][1], bodies, args.rounds)
            off = timed(servers["no cache"][1], bodies, args.rounds)
            print(f"{name:36} {on:10.2f} {off:12.2f} {on / off:7.2f}")
    finally:
        for proc, _ in servers.values():
            proc.terminate()
            proc.wait()


if __name__ == "__main__":
    main()
