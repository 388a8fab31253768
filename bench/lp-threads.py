#!/usr/bin/python3
"""bench/lp-threads.py [--rounds R] [--n N] [--scene FILE]: what the workers' default of rasterising on
their own thread (LP_NUM_THREADS=0, server/ContainerLimits.h) costs or saves against one rasteriser
thread per worker (--lp-threads 1, the default until 2026-12-17), two servers side by side in one
run. Each round sends N renders over one keep-alive connection to each server in turn, then 8
concurrent connections; medians over the rounds. Response cache off: every request is rendered.
Default scene: S1 (../shared/bench/s1.json)."""
import argparse, http.client, os, statistics, time

from benchlib import ROOT, Server, throughput

SHARED = os.path.join(os.path.dirname(ROOT), "shared", "bench")


def latency(port, body, n):
    c = http.client.HTTPConnection("127.0.0.1", port)
    out = []
    for _ in range(n):
        t = time.perf_counter()
        c.request("POST", "/v1/render", body, {"Content-Type": "application/json"})
        r = c.getresponse()
        r.read()
        if r.status != 200:
            raise SystemExit(f"render failed: {r.status}")
        out.append((time.perf_counter() - t) * 1000)
    return statistics.median(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--n", type=int, default=40)
    p.add_argument("--scene", default=os.path.join(SHARED, "s1.json"))
    args = p.parse_args()
    body = open(args.scene, "rb").read()
    servers = {"LP_NUM_THREADS=0 (default)": Server("--response-cache", "0"), "--lp-threads 1": Server("--response-cache", "0", "--lp-threads", "1")}
    results = {name: ([], []) for name in servers}
    try:
        for name, s in servers.items():  # warm both
            latency(s.port, body, 5)
        for _ in range(args.rounds):
            for name, s in servers.items():
                results[name][0].append(latency(s.port, body, args.n))
                results[name][1].append(throughput(s.port, body, 8, max(4, args.n // 4)))
    finally:
        for s in servers.values():
            s.stop()
    print(f"{os.path.basename(args.scene)}, {os.cpu_count()} cores, {args.rounds} rounds of {args.n}; medians over the rounds")
    base = "--lp-threads 1"
    for name, (lat, thr) in results.items():
        print(f"  {name:28} one client {statistics.median(lat):7.2f} ms ({statistics.median(lat) / statistics.median(results[base][0]):.2f}×), "
              f"8 connections {statistics.median(thr):6.0f} images/s ({statistics.median(thr) / statistics.median(results[base][1]):.2f}×)")


if __name__ == "__main__":
    main()
