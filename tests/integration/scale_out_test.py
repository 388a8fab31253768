"""Three `trompe serve` instances behind HAProxy (deploy/scale-out/run.sh), on loopback.

usage: scale_out_test.py TROMPE_BINARY SOURCE_DIR

In order, on one cluster: distinct scenes spread over the three instances; identical scenes reach
one instance, whose response cache answers the repeats (the Python client's X-Trompe-Scene-Hash);
an instance SIGKILLed under load costs no request (HAProxy retries it on another, renders being
idempotent); an instance draining after SIGTERM gets no new work while it still listens, and
exits 0. Prints the figures (requests, failed, retried, per-instance share).
"""

import collections
import hashlib
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

TROMPE = os.path.abspath(sys.argv[1])
SOURCE = os.path.abspath(sys.argv[2])
sys.path.insert(0, os.path.join(SOURCE, "clients", "python"))

from trompe_client import Client  # noqa: E402


def free_ports(count):
    """A free port and `count` free ports above another base, as run.sh numbers them (base + k)."""
    for _ in range(200):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            base = s.getsockname()[1]
        if base + count + 1 >= 65535:
            continue
        ports = [base + 1 + k for k in range(count + 1)]
        try:
            for p in ports:
                with socket.socket() as s:
                    s.bind(("127.0.0.1", p))
            return ports[0], base + 1  # HAProxy on base+1, instances on base+2 ...
        except OSError:
            continue
    raise RuntimeError("no free ports")


def scene(k, size=48):
    """Scene k: its own colour (so its own body, hash and render)."""
    return {
        "version": 1,
        "output": {"width": size, "height": size},
        "materials": {"m": {"diffuse": [(k % 97) / 97, 0.4, 0.8]}},
        "meshes": {"s": {"primitive": "sphere", "slices": 24, "stacks": 12}},
        "objects": [{"mesh": "s", "material": "m"}],
    }


class Balancer:
    def __init__(self, port):
        self.port = port

    def post(self, body, scene_hash=True):
        """(status, instance, X-Cache) of one render, through HAProxy."""
        data = json.dumps(body).encode()
        headers = {"Content-Type": "application/json", "Accept": "image/png"}
        if scene_hash:
            headers["X-Trompe-Scene-Hash"] = hashlib.sha256(data).hexdigest()
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        try:
            c.request("POST", "/v1/render", data, headers)
            r = c.getresponse()
            png = r.read()
            ok = r.status == 200 and png[:4] == b"\x89PNG"
            return (r.status if ok or r.status != 200 else -1), r.getheader("X-Trompe-Instance"), r.getheader("X-Cache")
        finally:
            c.close()

    def stats(self, socket_path):
        """HAProxy's `show stat` for the backend's servers: {name: {field: value}}."""
        with socket.socket(socket.AF_UNIX) as s:
            s.connect(socket_path)
            s.sendall(b"show stat\n")
            text = b""
            while chunk := s.recv(65536):
                text += chunk
        lines = text.decode().splitlines()
        fields = lines[0].lstrip("# ").split(",")
        rows = {}
        for line in lines[1:]:
            if not line:
                continue
            row = dict(zip(fields, line.split(",")))
            if row["pxname"] == "renderers":
                rows[row["svname"]] = row
        return rows


class ScaleOutTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.state = tempfile.mkdtemp(prefix="trompe-scale-out-")
        port, base = free_ports(3)
        env = dict(os.environ, TROMPE=TROMPE, TROMPE_LB_STATE=cls.state)
        # One worker each: three instances on a 2-core machine. The drain grace is long enough
        # for the drain test to see the instance still listening.
        cls.cluster = subprocess.Popen(
            ["bash", os.path.join(SOURCE, "deploy", "scale-out", "run.sh"), "--port", str(port), "--base-port", str(base),
             "--", "--workers", "1", "--drain-grace-ms", "4000"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        cls.balancer = Balancer(port)
        cls.sock = os.path.join(cls.state, "haproxy.sock")
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                rows = cls.balancer.stats(cls.sock)
                # UP after a passed check (HAProxy starts a server UP before its first check).
                if all(rows[f"t{k}"]["status"] == "UP" and rows[f"t{k}"]["check_status"] == "L7OK" for k in (1, 2, 3)):
                    break
            except (OSError, KeyError, IndexError):
                pass
            time.sleep(0.1)
        else:
            cls.tearDownClass()
            raise RuntimeError("the cluster did not come up: " + cls.logs())
        cls.pids = {k: int(open(os.path.join(cls.state, f"instance-{k}.pid")).read()) for k in (1, 2, 3)}

    @classmethod
    def tearDownClass(cls):
        cls.cluster.send_signal(signal.SIGTERM)
        try:
            cls.cluster.wait(30)
        except subprocess.TimeoutExpired:
            cls.cluster.kill()

    @classmethod
    def logs(cls):
        out = []
        for name in sorted(os.listdir(cls.state)):
            if name.endswith(".log"):
                out.append(f"--- {name}\n" + open(os.path.join(cls.state, name)).read()[-2000:])
        return "\n".join(out)

    def load(self, first, count, threads=4, during=None, size=48, scene_hash=True):
        """Renders scenes first..first+count-1 from `threads` threads; `during` runs once a third
        are done. Returns the list of (status, instance, cache)."""
        results, lock, next_k = [], threading.Lock(), [first]
        third = threading.Event()

        def worker():
            while True:
                with lock:
                    k = next_k[0]
                    if k >= first + count:
                        return
                    next_k[0] += 1
                try:
                    answer = self.balancer.post(scene(k, size), scene_hash)
                except OSError as e:
                    answer = (f"{type(e).__name__}", None, None)
                with lock:
                    results.append(answer)
                    if len(results) >= count // 3:
                        third.set()

        pool = [threading.Thread(target=worker) for _ in range(threads)]
        for t in pool:
            t.start()
        if during:
            third.wait(60)
            during()
        for t in pool:
            t.join()
        return results

    @staticmethod
    def in_flight(port):
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
        try:
            c.request("GET", "/metrics")
            for line in c.getresponse().read().decode().splitlines():
                if line.startswith("trompe_jobs_in_flight "):
                    return float(line.split()[1])
        finally:
            c.close()
        return 0

    def test_1_distinct_scenes_spread_over_the_instances(self):
        results = self.load(0, 60)
        self.assertEqual([r for r in results if r[0] != 200], [])
        share = collections.Counter(r[1] for r in results)
        print(f"\nspread: 60 requests, per instance {dict(sorted(share.items()))}", flush=True)
        self.assertEqual(set(share), {"t1", "t2", "t3"})
        for name, n in share.items():
            self.assertGreaterEqual(n, 6, f"{name} got {n} of 60")

    def test_2_identical_scenes_reach_one_instance_and_its_cache(self):
        # Through the Python client, which sends X-Trompe-Scene-Hash itself.
        client = Client(f"http://127.0.0.1:{self.balancer.port}", retries=0)
        seen = []
        for _ in range(6):
            png = client.render(scene(1000, 40))
            self.assertEqual(png[:4], b"\x89PNG")
            seen.append((client.last_headers.get("X-Trompe-Instance"), client.last_headers.get("X-Cache")))
        print(f"\naffinity: {seen}", flush=True)
        self.assertEqual(len({instance for instance, _ in seen}), 1, seen)
        self.assertEqual([cache for _, cache in seen], ["miss"] + ["hit"] * 5)

    def test_3_an_instance_killed_under_load_costs_no_request(self):
        before = self.balancer.stats(self.sock)

        def kill():
            # While t2 has a render in flight, so that one request must be retried elsewhere.
            deadline = time.time() + 3
            while time.time() < deadline and self.in_flight(self.balancer.port + 2) == 0:
                pass
            self.killed_busy = self.in_flight(self.balancer.port + 2) > 0
            os.kill(self.pids[2], signal.SIGKILL)

        # Round robin (no hash header): a third of the load goes to t2 until it dies.
        results = self.load(2000, 90, during=kill, size=256, scene_hash=False)
        # HAProxy marks t2 DOWN at its next failed check (inter 200ms fall 1); the load may end first.
        deadline = time.time() + 3
        after = self.balancer.stats(self.sock)
        while "DOWN" not in after["t2"]["status"] and time.time() < deadline:
            time.sleep(0.05)
            after = self.balancer.stats(self.sock)
        failed = [r for r in results if r[0] != 200]
        retried = sum(int(after[f"t{k}"]["wretr"] or 0) - int(before[f"t{k}"]["wretr"] or 0) for k in (1, 2, 3))
        redispatched = sum(int(after[f"t{k}"]["wredis"] or 0) - int(before[f"t{k}"]["wredis"] or 0) for k in (1, 2, 3))
        share = collections.Counter(r[1] for r in results)
        print(f"\nkill: {len(results)} requests, {len(failed)} failed, {retried} retried, {redispatched} redispatched, "
              f"per instance {dict(sorted((str(k), v) for k, v in share.items()))}, t2 {after['t2']['status']}, "
              f"killed {'with a render in flight' if self.killed_busy else 'idle'}", flush=True)
        self.assertEqual(len(results), 90)
        self.assertEqual(failed, [])
        self.assertIn("DOWN", after["t2"]["status"])
        if self.killed_busy:
            self.assertGreaterEqual(retried + redispatched, 1, "t2 died with a render in flight")
        # t2's share ends at the kill: it served only requests answered before it.
        self.assertLess(share.get("t2", 0), 60)

    def test_4_a_draining_instance_gets_no_new_work(self):
        os.kill(self.pids[1], signal.SIGTERM)
        deadline = time.time() + 3
        while time.time() < deadline and "DOWN" not in self.balancer.stats(self.sock)["t1"]["status"]:
            time.sleep(0.05)
        self.assertIn("DOWN", self.balancer.stats(self.sock)["t1"]["status"], "HAProxy saw /readyz 503 draining")
        results = self.load(3000, 30)
        # t1 still listens (its drain grace is 4 s) but got none of them.
        with socket.create_connection(("127.0.0.1", self.balancer.port + 1), timeout=2):
            pass
        share = collections.Counter(r[1] for r in results)
        print(f"\ndrain: 30 requests while t1 drains, per instance {dict(share)}", flush=True)
        self.assertEqual([r for r in results if r[0] != 200], [])
        self.assertEqual(set(share), {"t3"})
        # ... and exits 0 once its grace and its work are over.
        exit_file = os.path.join(self.state, "instance-1.exit")
        deadline = time.time() + 20
        while time.time() < deadline and not os.path.exists(exit_file):
            time.sleep(0.1)
        log = open(os.path.join(self.state, "instance-1.log")).read()
        self.assertIn("draining", log)
        self.assertTrue(os.path.exists(exit_file), log[-1500:])
        time.sleep(0.05)  # written, then closed
        self.assertEqual(open(exit_file).read().strip(), "0", log[-1500:])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
