#!/usr/bin/python3
"""A scene whose string holds N escapes (an OBJ mesh's "\\n" line ends, or a hostile body), through
the service: the server counts the body's values as it arrives and the worker again before its
parse (protocol/JsonScan.cpp). The count must stay linear in the body's size.

usage: bench/escaped-strings.py [--sizes 250000,1000000,4000000] [--previous OLD/build/trompe]
Prints, per size, the answer's status and time for this build (and the previous one).
"""
import argparse, http.client, os, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import TROMPE, Server  # noqa: E402


def timed(binary, n):
    body = ('{"version": 1, "meshes": {"s": {"format": "obj", "data": "' + "\\n" * n + '"}}, "objects": []}').encode()
    server = Server("--workers", "1", binary=binary)
    try:
        c = http.client.HTTPConnection("127.0.0.1", server.port, timeout=900)
        t = time.perf_counter()
        c.request("POST", "/v1/render", body, {"Content-Type": "application/json"})
        r = c.getresponse()
        r.read()
        return r.status, (time.perf_counter() - t) * 1000, len(body)
    finally:
        server.stop()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="250000,1000000,4000000")
    ap.add_argument("--previous")
    args = ap.parse_args()
    print("| escapes | body | this build | previous |\n|---|---|---|---|")
    for n in (int(x) for x in args.sizes.split(",")):
        status, ms, size = timed(TROMPE, n)
        before = ""
        if args.previous:
            s0, ms0, _ = timed(args.previous, n)
            before = f"{s0} in {ms0:.0f} ms ({ms0 / ms:.1f}×)"
        print(f"| {n} | {size / 1e6:.1f} MB | {status} in {ms:.0f} ms | {before} |", flush=True)


if __name__ == "__main__":
    main()
