#!/usr/bin/python3
"""A bounded soak of a real `trompe serve`: mixed valid and hostile traffic, with worker kills.

    bench/soak.py [--minutes 20] [--clients 8] [--hostile 0.15] [--kill-every 60] [--workers 2]
                  [--binary build/trompe] [--sample-every 30] [--cgroup MIB] [--costly N]

Starts its own server on a free loopback port (nothing else is ever contacted) and stops by
itself. Every valid answer is compared byte for byte with the first answer for that scene. Every
hostile request must be answered 4xx (or be closed, for bytes that are not HTTP) and must never
end the server. A valid request may be shed (503 with Retry-After) or be the casualty of a kill
(500 naming SIGKILL), at most one per kill; anything else is lost. RSS and file descriptors of
the server and its workers are sampled. Prints a table and exits 1 on any lost or changed answer,
a worker that died by itself (SIGSEGV, SIGABRT...), or a server that ended.

--kill-every 2 kills workers while others start: the mode that looks for the SIGSEGV of the
hardening issue (a worker dying by itself shows as a 500 naming its signal). --cores DIR runs the
server in DIR with core dumps on (kernel.core_pattern "core" writes them there) and --crash-dir
DIR (a crashed worker's last 8 job bodies), and prints the stack of each core with gdb.
--cgroup MIB runs the server and its workers in a memory cgroup of its own (v2 memory.max, or v1,
no swap; as root) and reports its peak; any OOM kill there fails the soak (a worker's is an answer
lost). --costly N adds N clients that render, in turn, the costliest scenes of four kinds that the
server's --max-scene-memory admits (97 % of it by the cost model, as bench/container-memory.sh):
with --costly 2 the costliest admitted scenes render two at a time beside the mixed traffic. Their
answers are checked as the others are (byte-identical 200s, a shed 503 or a kill's 500).
Standard library only."""

import argparse
import base64
import http.client
import json
import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def proc_stats(pid):
    """(RSS in MiB, open fds) of one process, or (0, 0) if it is gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            rss = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024
        return rss, len(os.listdir(f"/proc/{pid}/fd"))
    except (OSError, StopIteration):
        return 0, 0


class MemoryCgroup:
    """A memory cgroup of LIMIT MiB for the server (v2, or v1), removed at the end."""

    def __init__(self, limit_mib):
        self.v2 = os.path.exists("/sys/fs/cgroup/cgroup.controllers")
        base = "/sys/fs/cgroup" if self.v2 else "/sys/fs/cgroup/memory"
        self.path = f"{base}/trompe-soak-{os.getpid()}"
        os.mkdir(self.path)
        limit = str(limit_mib << 20)
        if self.v2:
            self.write("memory.max", limit)
            self.write("memory.swap.max", "0", optional=True)
        else:
            self.write("memory.limit_in_bytes", limit)
            self.write("memory.memsw.limit_in_bytes", limit, optional=True)

    def write(self, name, value, optional=False):
        try:
            with open(f"{self.path}/{name}", "w") as f:
                f.write(value)
        except OSError:
            if not optional:
                raise

    def read(self, name):
        with open(f"{self.path}/{name}") as f:
            return f.read()

    def join(self):  # in the child, before exec
        self.write("cgroup.procs", str(os.getpid()))

    def current_mib(self):
        return int(self.read("memory.current" if self.v2 else "memory.usage_in_bytes")) / 2**20

    def peak_mib(self):
        try:
            return int(self.read("memory.peak" if self.v2 else "memory.max_usage_in_bytes")) / 2**20
        except OSError:
            return float("nan")  # memory.peak is newer than some kernels

    def oom_kills(self):
        text = self.read("memory.events" if self.v2 else "memory.oom_control")
        return next((int(line.split()[1]) for line in text.splitlines() if line.startswith("oom_kill ")), 0)

    def remove(self):
        for _ in range(50):
            try:
                os.rmdir(self.path)
                return
            except OSError:
                time.sleep(0.1)


def costliest_scenes(budget):
    """The costliest scenes of four kinds that a per-render budget of `budget` bytes admits, as JSON bodies (bench/container-memory.sh renders them too)."""
    def scene(output, shading, mesh, textures=None, material=None):
        s = {"version": 1, "output": output, "shading": shading, "meshes": {"m": mesh}, "objects": [{"mesh": "m"}]}
        if textures:
            s["textures"], s["materials"], s["objects"][0]["material"] = textures, {"t": material}, "t"
        return s
    fill = 0.97 * budget
    side4 = min(8192, int((fill / (8 + 4 * 9)) ** 0.5))
    stacks = min(4096, int(fill / 90 / (2 * 4096)))
    toon = min(4096, int((fill / (8 + 9 + 24)) ** 0.5))
    frame = int(((fill - 4096 * 4096 * 24 * 1.2) / (8 + 4 * 9)) ** 0.5)
    scenes = {
        f"costly {side4}² ×4": scene({"width": side4, "height": side4, "samples": 4}, "phong", {"primitive": "sphere"}),
        f"costly {2 * 4096 * stacks / 1e6:.1f}M-triangle sphere": scene({}, "phong", {"primitive": "sphere", "slices": 4096, "stacks": stacks}),
        f"costly {toon}² toon": scene({"width": toon, "height": toon}, "toon", {"primitive": "torus"}),
        f"costly checker 4096², {frame}² ×4": scene({"width": frame, "height": frame, "samples": 4}, "phong", {"primitive": "plane"},
                                                   {"c": {"source": {"checker": {"size": [4096, 4096]}}}}, {"texture": "c"}),
    }
    return {name: json.dumps(s).encode() for name, s in scenes.items()}


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(p) for p in f.read().split()]
    except OSError:
        return []


class Soak:
    def __init__(self, args):
        self.args = args
        self.port = free_port()
        self.lock = threading.Lock()
        self.counts = {k: 0 for k in ["valid", "ok", "shed", "casualty", "lost", "changed", "hostile", "hostile_ok", "hostile_bad", "selfdeath"]}
        self.kills = 0
        self.problems = []
        self.reference = {}
        self.stop = threading.Event()
        names = sorted(f for f in os.listdir(os.path.join(ROOT, "examples")) if f.endswith(".json"))
        self.scenes = {n: open(os.path.join(ROOT, "examples", n), "rb").read() for n in names}
        # Format 1.2's outputs the examples do not ask for: 16-bit colour with the uv and object_id
        # buffers, over the shadows, transparency and instances examples (as they have landed).
        for n in ["shadows.json", "transparency.json", "instances.json"]:
            if n in self.scenes:
                deep = json.loads(self.scenes[n])
                deep["output"].update({"bit_depth": 16, "buffers": ["color", "uv", "object_id"]})
                self.scenes[n[:-5] + "-16-bit-uv.json"] = json.dumps(deep).encode()
        self.costly = {}  # filled from the server's budget once it is up (--costly)
        self.cgroup = MemoryCgroup(args.cgroup) if args.cgroup else None

    def count(self, key, problem=None):
        with self.lock:
            self.counts[key] += 1
            if problem and len(self.problems) < 20:
                self.problems.append(problem)

    def start(self):
        env = dict(os.environ)
        self.log = open(os.path.join(ROOT, "build", "soak-server.log"), "wb")
        cwd, preexec = None, None
        if self.args.cores:
            import resource
            os.makedirs(self.args.cores, exist_ok=True)
            cwd = self.args.cores
            preexec = lambda: resource.setrlimit(resource.RLIMIT_CORE, (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
        if self.cgroup:
            cores_too = preexec
            preexec = lambda: (self.cgroup.join(), cores_too and cores_too())
        crash = ["--crash-dir", os.path.abspath(self.args.cores)] if self.args.cores else []
        # No response cache unless asked: the valid scenes repeat, and every answer should be a worker's.
        cache = ["--response-cache", self.args.response_cache]
        self.server = subprocess.Popen([os.path.abspath(self.args.binary), "serve", "--port", str(self.port), "--workers", str(self.args.workers), *crash, *cache, *self.args.serve_arg],
                                       stderr=self.log, stdout=self.log, env=env, cwd=cwd, preexec_fn=preexec)
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=5)
                c.request("GET", "/readyz")
                if c.getresponse().status == 200:
                    self.log.flush()
                    with open(os.path.join(ROOT, "build", "soak-server.log"), encoding="utf-8", errors="replace") as f:
                        budget = next((int(line.split(" MiB per render")[0].split()[-1]) for line in f if " MiB per render" in line), 0)
                    if self.args.costly:
                        self.costly = costliest_scenes(budget << 20)
                    self.refused = self.over_budget()
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise SystemExit("trompe serve did not become ready")

    def over_budget(self):
        """The examples this server's budget refuses (a 422 over-budget, as in a small container):
        left out of the valid traffic, and named in the report."""
        refused = []
        for name in list(self.scenes):
            c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
            status, data, _ = self.render(c, self.scenes[name])
            if status == 422 and b"over-budget" in data:
                refused.append(name)
                del self.scenes[name]
        return refused

    def render(self, conn, body):
        conn.request("POST", "/v1/render", body=body, headers={"Content-Type": "application/json"})
        r = conn.getresponse()
        return r.status, r.read(), r

    def valid(self, conn, name):
        status, data, r = self.render(conn, self.costly[name] if name in self.costly else self.scenes[name])
        self.count("valid")
        if status == 200:
            with self.lock:
                first = self.reference.setdefault(name, data)
            if data == first:
                self.count("ok")
            else:
                self.count("changed", f"{name}: bytes differ from the first answer")
        elif status == 503 and r.getheader("Retry-After"):
            self.count("shed")
        elif status == 500 and b"SIGKILL" in data:
            self.count("casualty")
        elif status == 500 and b"killed by" in data:
            self.count("selfdeath", f"{name}: {data[:200]!r}")
        else:
            self.count("lost", f"{name}: {status} {data[:200]!r}")

    def raw(self, data, slow=False):
        s = socket.create_connection(("127.0.0.1", self.port), timeout=10)
        try:
            if slow:
                for b in data[:40]:
                    s.sendall(bytes([b]))
                    time.sleep(0.01)
                return b""
            s.sendall(data)
            s.shutdown(socket.SHUT_WR)
            out = b""
            # The status line; a 500's whole answer (it names the signal that ended the worker).
            while len(out) < 64 or out[9:12] == b"500" and len(out) < 8192:
                chunk = s.recv(4096)
                if not chunk:
                    break
                out += chunk
            return out
        finally:
            s.close()

    def hostile(self, rng):
        kind = rng.randrange(7)
        name = rng.choice(list(self.scenes))
        body = self.scenes[name]
        post = lambda b, extra=b"": (b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nConnection: close\r\n" + extra +
                                     b"Content-Length: " + str(len(b)).encode() + b"\r\n\r\n" + b)
        if kind == 0:
            req = b"GET /" + bytes(rng.randrange(256) for _ in range(8)).replace(b" ", b"x").replace(b"\r", b"x").replace(b"\n", b"x") + b" HTTP/1.1\r\nHost: x\r\n\r\n"
        elif kind == 1:
            b = bytearray(body)
            for _ in range(rng.randrange(1, 8)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            req = post(bytes(b))
        elif kind == 2:
            req = (b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\nX: " +
                   b"a" * rng.choice([100, 65536, 70000]) + b"\r\n\r\n")
        elif kind == 3:
            req = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        elif kind == 4:
            req = post(body.replace(b'"version"', b'"v\xffrsion"'))
        elif kind == 5:
            self.raw(b"POST /v1/render HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n", slow=True)
            self.count("hostile")
            self.count("hostile_ok")
            return
        else:
            req = (b"POST /v1/render HTTP/1.0\r\nHost: x\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n" +
                   hex(len(body))[2:].encode() + b"\r\n" + body + b"\r\n0\r\n\r\n")
        answer = self.raw(req)
        self.count("hostile")
        status = int(answer[9:12]) if answer.startswith(b"HTTP/1.1 ") and answer[9:12].isdigit() else 0
        # Garbage may be closed without an answer; a mutated scene may still be valid (200), or
        # be shed (503) or meet a worker the killer ended (500 naming SIGKILL) like any render. A
        # worker that a mutated scene ends by itself (500 naming SIGSEGV...) is a finding.
        if status == 0 and kind == 3 or 400 <= status < 500 or status in (200, 503) or status == 500 and kind == 1 and b"SIGKILL" in answer:
            self.count("hostile_ok")
        else:
            self.count("hostile_bad", f"hostile kind {kind}: {answer[:120]!r}")

    def client(self, seed):
        rng = random.Random(seed)
        conn = None
        while not self.stop.is_set():
            try:
                if rng.random() < self.args.hostile:
                    self.hostile(rng)
                    continue
                if conn is None:
                    conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
                self.valid(conn, rng.choice(list(self.scenes)))
            except (OSError, http.client.HTTPException) as e:
                self.count("lost", f"connection: {e!r}")
                conn = None

    def costly_client(self, index):
        names = sorted(self.costly)
        conn, k = None, index
        while not self.stop.is_set():
            try:
                if conn is None:
                    conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=300)
                self.valid(conn, names[k % len(names)])
                k += 1
            except (OSError, http.client.HTTPException) as e:
                self.count("lost", f"costly connection: {e!r}")
                conn = None

    def killer(self):
        rng = random.Random(1)
        while not self.stop.wait(self.args.kill_every):
            workers = children(self.server.pid)
            if workers:
                os.kill(rng.choice(workers), signal.SIGKILL)
                with self.lock:
                    self.kills += 1

    def sample(self, elapsed):
        srss, sfds = proc_stats(self.server.pid)
        workers = children(self.server.pid)
        stats = [proc_stats(w) for w in workers]
        with self.lock:
            c = dict(self.counts)
            kills = self.kills
        print(f"{elapsed:7.0f} {c['valid']:8d} {c['ok']:8d} {c['shed']:6d} {c['casualty']:5d}/{kills:<4d} {c['lost']:5d} {c['changed']:7d} "
              f"{c['hostile']:8d} {c['hostile_bad']:5d} {c['selfdeath']:5d} {srss:8.1f} {sfds:5d} {sum(r for r, _ in stats):8.1f} "
              f"{sum(f for _, f in stats):5d}" + (f" {self.cgroup.current_mib():7.0f}" if self.cgroup else ""), flush=True)

    def run(self):
        self.start()
        start = time.time()
        print(f"soak: {self.args.minutes} min, {self.args.clients} clients, {self.args.hostile:.0%} hostile, a worker killed every "
              f"{self.args.kill_every} s, server pid {self.server.pid} on port {self.port}")
        if self.cgroup:
            print(f"memory cgroup {self.cgroup.path}: {self.args.cgroup} MiB")
        if self.costly:
            print("costliest admitted scenes, in turn: " + ", ".join(self.costly))
        if self.refused:
            print("examples over this server's --max-scene-memory, left out: " + ", ".join(self.refused))
        print("   time    valid       ok   shed  kill-cost  lost changed  hostile   bad  self srv-MiB srvfd wrk-MiB wrkfd" + (" cg-MiB" if self.cgroup else ""))
        threads = [threading.Thread(target=self.client, args=(i,), daemon=True) for i in range(self.args.clients)]
        threads += [threading.Thread(target=self.costly_client, args=(i,), daemon=True) for i in range(self.args.costly)]
        threads.append(threading.Thread(target=self.killer, daemon=True))
        for t in threads:
            t.start()
        self.sample(0)
        end = start + self.args.minutes * 60
        while time.time() < end and self.server.poll() is None:
            time.sleep(min(self.args.sample_every, max(0.1, end - time.time())))
            self.sample(time.time() - start)
        self.stop.set()
        for t in threads:
            t.join(timeout=90)
        alive = self.server.poll() is None
        self.sample(time.time() - start)
        if alive:
            self.server.send_signal(signal.SIGINT)
            self.server.wait(timeout=60)
        c = self.counts
        print(f"\n{c['valid']} valid requests: {c['ok']} byte-identical, {c['shed']} shed (503), {c['casualty']} cost by {self.kills} kills, "
              f"{c['lost']} lost, {c['changed']} changed; {c['hostile']} hostile, {c['hostile_bad']} answered wrongly; "
              f"{c['selfdeath']} workers died by themselves; server {'alive' if alive else 'ENDED'}")
        for p in self.problems:
            print("  ", p)
        if self.args.cores:
            cores = [f for f in os.listdir(self.args.cores) if f.startswith("core")]
            print(f"{len(cores)} core dump(s) in {self.args.cores}")
            for core in cores:
                subprocess.run(["gdb", "-batch", "-ex", "bt 30", os.path.abspath(self.args.binary), os.path.join(self.args.cores, core)])
        oom = 0
        if self.cgroup:
            oom = self.cgroup.oom_kills()
            print(f"memory cgroup: peak {self.cgroup.peak_mib():.0f} MiB of {self.args.cgroup} MiB; OOM kills: {oom}")
            self.cgroup.remove()
        ok = oom == 0 and alive and c["lost"] == 0 and c["changed"] == 0 and c["hostile_bad"] == 0 and c["selfdeath"] == 0 and c["casualty"] <= self.kills
        print("PASS" if ok else "FAIL")
        return 0 if ok else 1


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--minutes", type=float, default=20)
    p.add_argument("--clients", type=int, default=8)
    p.add_argument("--hostile", type=float, default=0.15)
    p.add_argument("--kill-every", type=float, default=60)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--response-cache", default="0", help="the server's --response-cache (default 0: every render by a worker)")
    p.add_argument("--sample-every", type=float, default=30)
    p.add_argument("--serve-arg", action="append", default=[], help="one more argument for trompe serve (repeatable), e.g. --serve-arg=--lp-threads=0")
    p.add_argument("--binary", default=os.path.join(ROOT, "build", "trompe"))
    p.add_argument("--cores", help="run the server in this folder with core dumps on, and print their stacks")
    p.add_argument("--cgroup", type=int, default=0, metavar="MIB", help="run the server in a memory cgroup of MIB (as root); an OOM kill fails the soak")
    p.add_argument("--costly", type=int, default=0, metavar="N", help="N more clients rendering the costliest admitted scenes in turn")
    sys.exit(Soak(p.parse_args()).run())


if __name__ == "__main__":
    main()
