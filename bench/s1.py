#!/usr/bin/python3
"""bench/s1.py [--n N]: S1 (../shared/bench/s1.json) measured side by side in one run, every figure
beside its baseline from the same run (this machine is shared and noisy: only ratios travel):

- latency: one keep-alive HTTP client, POST /v1/render of S1, against a server without response
  cache (every request rendered by a worker), the repeat with the cache, the raw EGL floor in process
  (bench/floor: minimal EGL render + readback + libspng, no culling), three.js r187 in headless
  Chromium (../shared/bench/three_bench.js, when chromium and three are installed: see its README);
- throughput: 8 concurrent connections against the server, and one floor process per core (the
  better of LP_NUM_THREADS=0 and 1);
- cold start: `trompe render S1 -o x.png` and `trompe --help`, against the floor's whole process;
  a fresh worker's first S1 against its warm renders;
- an idle worker's resident memory.
The floor runs before and after the service, and the figures use the mean of the two; it rasterises
on its own thread (LP_NUM_THREADS=0), as the service's workers do."""
import argparse, http.client, json, os, re, statistics, subprocess, sys, tempfile, time

from benchlib import ROOT, TROMPE, Server, throughput

SHARED = os.path.join(os.path.dirname(ROOT), "shared", "bench")
FLOOR = os.path.join(ROOT, "build", "bench", "floor")
# The floor rasterises as the service's workers do by default: on the rendering thread
# (LP_NUM_THREADS=0; server/ContainerLimits.h, workerShape).
FLOOR_ENV = {**os.environ, "LP_NUM_THREADS": "0"}


def worker_ms(response):
    """The worker's stages of one render, summed from its Server-Timing header."""
    return sum(float(d) for d in re.findall(r"dur=([\d.]+)", response.getheader("Server-Timing", "")))


def latencies(port, body, n, first=None, stages=None):
    c = http.client.HTTPConnection("127.0.0.1", port)
    out = []
    for i in range(n + 3):
        t = time.perf_counter()
        c.request("POST", "/v1/render", body, {"Content-Type": "application/json"})
        r = c.getresponse()
        png = r.read()
        if r.status != 200 or not png.startswith(b"\x89PNG"):
            raise SystemExit(f"render failed: {r.status} {png[:200]!r}")
        if i == 0 and first is not None:  # a fresh worker's first render: over HTTP, and its Server-Timing stages
            first.append((time.perf_counter() - t) * 1000)
            first.append(worker_ms(r))
        if i == 3 and first is not None:
            first.append(worker_ms(r))
        if i >= 3:
            out.append((time.perf_counter() - t) * 1000)
            if stages is not None:
                stages.append(worker_ms(r))
    return out


def floor(frames):
    return json.loads(subprocess.run([FLOOR, "--frames", str(frames)], capture_output=True, text=True, check=True, env=FLOOR_ENV).stdout)


def floor_throughput(frames, lp_threads):
    cores = os.cpu_count()
    t = time.perf_counter()
    env = {**os.environ, "LP_NUM_THREADS": str(lp_threads)}
    procs = [subprocess.Popen([FLOOR, "--frames", str(frames)], stdout=subprocess.DEVNULL, env=env) for _ in range(cores)]
    for p in procs:
        p.wait()
    return cores * (frames + 1) / (time.perf_counter() - t), cores


def wall_ms(cmd, runs=5):
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def three(n):
    script = os.path.join(SHARED, "three_bench.js")
    peer = os.environ.get("PEER_THREE_DIR", os.path.expanduser("~/.cache/trompe-peer-three"))
    if not (os.path.exists("/usr/bin/chromium") and os.path.isdir(os.path.join(peer, "node_modules", "three"))):
        return None
    r = subprocess.run(["node", script, "--scene", "s1", "--n", str(n), "--gl", "angle-gl-egl"], capture_output=True, text=True, timeout=300)
    try:
        return json.loads(r.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        print("three.js failed:", r.stderr[-500:], file=sys.stderr)
        return None


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=100)
    args = p.parse_args()
    body = open(os.path.join(SHARED, "s1.json"), "rb").read()
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"machine: {os.cpu_count()} cores, {model}; S1 = 512², sphere 64×32, one point light, Phong; medians of {args.n}")

    floor_before = floor(args.n)
    plain = Server("--response-cache", "0")
    first, stages = [], []
    render_ms = latencies(plain.port, body, args.n, first, stages)
    busy = throughput(plain.port, body, 8, max(10, args.n // 4))
    rss = [int(float(l.split()[-1])) for l in open_metrics(plain.port) if l.startswith("trompe_worker_resident_memory_bytes")]
    plain.stop()
    cached = Server()
    repeat_ms = latencies(cached.port, body, args.n)
    cached.stop()
    floor_after = floor(args.n)
    # The floor's best: one process per core, rasterising on its own thread or with one rasteriser thread.
    floor_by_threads = {lp: floor_throughput(max(50, args.n), lp)[0] for lp in (0, 1)}
    floor_images, cores = max(floor_by_threads.values()), os.cpu_count()
    peer = three(21)
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "s1.json")
        open(scene, "wb").write(body)
        cold_render = wall_ms([TROMPE, "render", scene, "-o", os.path.join(d, "x.png")])
        cold_help = wall_ms([TROMPE, "--help"])
        cold_floor = wall_ms([FLOOR, "--frames", "1"])

    floor_ms = (floor_before["median_ms"] + floor_after["median_ms"]) / 2
    trompe_ms = statistics.median(render_ms)
    rows = [
        ("floor in process (render+readback+libspng)", floor_ms, f"before {floor_before['median_ms']:.2f}, after {floor_after['median_ms']:.2f}", 1.0),
        ("trompe over HTTP, rendered by a worker", trompe_ms, f"p90 {sorted(render_ms)[len(render_ms) * 9 // 10]:.2f}", trompe_ms / floor_ms),
        ("trompe over HTTP, repeat from the cache", statistics.median(repeat_ms), "", statistics.median(repeat_ms) / floor_ms),
    ]
    if peer:
        rows.append(("three.js in headless Chromium (render+toDataURL)", peer["warm_median_ms"], "", peer["warm_median_ms"] / floor_ms))
    print(f"\n{'latency':52} {'ms':>8} {'× floor':>8}")
    for name, ms, note, ratio in rows:
        print(f"  {name:50} {ms:8.2f} {ratio:8.2f}   {note}")
    if peer:
        print(f"  trompe / three.js: {trompe_ms / peer['warm_median_ms']:.2f}")
    print(f"\nthroughput: trompe, 8 connections: {busy:.0f} images/s; floor, {cores} processes: {floor_by_threads[0]:.0f} images/s with LP_NUM_THREADS=0, "
          f"{floor_by_threads[1]:.0f} with 1; ratio to the better {busy / floor_images:.2f}")
    handoff = [a - b for a, b in zip(render_ms, stages)]
    print(f"HTTP and worker hand-off (request time less the worker's Server-Timing stages, this Python client included): "
          f"median {statistics.median(handoff):.2f} ms")
    print(f"a fresh worker's first S1: {first[0]:.2f} ms over HTTP ({first[0] / trompe_ms:.2f}× a warm request); in the worker "
          f"(Server-Timing) {first[1]:.2f} ms, {first[1] / first[2]:.2f}× a warm render's {first[2]:.2f}")
    print(f"cold: trompe render S1 {cold_render:.0f} ms, trompe --help {cold_help:.0f} ms, floor process {cold_floor:.0f} ms; render/floor {cold_render / cold_floor:.2f}")
    if rss:
        print(f"idle worker after S1 renders: {max(rss) / 2**20:.0f} MB resident (largest of {len(rss)})")


def open_metrics(port):
    c = http.client.HTTPConnection("127.0.0.1", port)
    c.request("GET", "/metrics")
    return c.getresponse().read().decode().splitlines()


if __name__ == "__main__":
    main()
