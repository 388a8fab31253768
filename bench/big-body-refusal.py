#!/usr/bin/python3
"""How soon a document over the JSON-value budget is refused (issue 10: 60 MB of "0," in extras).

A client sends a 60 MB scene, mostly ",0" in `extras`, to `trompe serve --max-scene-memory 512MiB`
(the default for two workers in a 2 GiB container: 11.2 million values at 48 B each), writing
as fast as the socket takes it from one thread while another waits for the answer. Printed:
when the 422 arrived, how much of the body had been written by then, and, as the baseline in
the same run, the time to upload the whole body to a server that reads it all (the same body
under a budget it fits, answered 422 by a worker... or rendered).

usage: bench/big-body-refusal.py [--megabytes 60] [--runs 5]
"""
import argparse, os, socket, statistics, sys, threading, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from benchlib import Server  # noqa: E402


def send(port, body, answer_first=True):
    s = socket.create_connection(("127.0.0.1", port))
    head = f"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n".encode()
    sent = [0]

    def writer():
        try:
            s.sendall(head)
            view = memoryview(body)
            while sent[0] < len(body):
                n = s.send(view[sent[0]:sent[0] + 65536])
                sent[0] += n
        except OSError:
            pass

    t0 = time.perf_counter()
    thread = threading.Thread(target=writer)
    thread.start()
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = s.recv(65536)
        if not chunk:
            break
        data += chunk
    answered = time.perf_counter() - t0
    at = sent[0]
    s.close()
    thread.join()
    return int(data.split(b" ", 2)[1]) if data else 0, answered * 1000, at


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--megabytes", type=int, default=60)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    start = b'{"version": 1, "meshes": {}, "objects": [], "extras": [0'
    body = start + b",0" * ((args.megabytes * 1000000 - len(start) - 2) // 2) + b"]}"
    refusing = Server("--workers", "1", "--max-body", str(len(body) + 1000), "--max-scene-memory", "512MiB")
    reading = Server("--workers", "1", "--max-body", str(len(body) + 1000), "--max-scene-memory", "2GiB")
    try:
        r, w = [], []
        for _ in range(args.runs):
            r.append(send(refusing.port, body))
            w.append(send(reading.port, body))
        print(f"# bench/big-body-refusal.py: a {len(body) / 1e6:.0f} MB body of ',0' in extras, {args.runs} runs, medians")
        print("| server | status | answered after | body written by then |")
        print("|---|---|---|---|")
        print(f"| --max-scene-memory 512MiB (over budget) | {r[0][0]} | {statistics.median(x[1] for x in r):.0f} ms | "
              f"{statistics.median(x[2] for x in r) / 1e6:.1f} MB |")
        print(f"| --max-scene-memory 2GiB (within: read whole, parsed by a worker) | {w[0][0]} | {statistics.median(x[1] for x in w):.0f} ms | "
              f"{statistics.median(x[2] for x in w) / 1e6:.1f} MB |")
    finally:
        refusing.stop()
        reading.stop()


if __name__ == "__main__":
    main()
