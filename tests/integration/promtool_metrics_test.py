"""/metrics passes Prometheus's own linter, `promtool check metrics` (Debian's prometheus package),
after traffic of every kind: renders (a miss and a cache hit), a 422, a compare, a 404.

usage: promtool_metrics_test.py TROMPE_BINARY SOURCE_DIR
"""

import http.client
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import unittest

TROMPE = os.path.abspath(sys.argv[1])
PROMTOOL = shutil.which("promtool") or "/usr/bin/promtool"

SCENE = {"version": 1, "output": {"width": 32, "height": 32}, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s"}]}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def promtool(text):
    return subprocess.run([PROMTOOL, "check", "metrics"], input=text, capture_output=True, text=True, timeout=60)


class PromtoolMetricsTest(unittest.TestCase):
    def setUp(self):
        self.port = free_port()
        self.server = subprocess.Popen([TROMPE, "serve", "--port", str(self.port), "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 30
        while time.time() < deadline:
            try:
                if self.call("GET", "/readyz")[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.05)
        self.fail("trompe serve did not become ready")

    def tearDown(self):
        self.server.send_signal(signal.SIGINT)
        self.server.wait(30)

    def call(self, method, path, body=None):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        try:
            c.request(method, path, body, {"Content-Type": "application/json"} if body else {})
            r = c.getresponse()
            return r.status, r.read()
        finally:
            c.close()

    def test_metrics_pass_promtool_after_every_kind_of_request(self):
        scene = json.dumps(SCENE)
        self.assertEqual(self.call("POST", "/v1/render", scene)[0], 200)
        self.assertEqual(self.call("POST", "/v1/render", scene)[0], 200)  # a response-cache hit
        self.assertEqual(self.call("POST", "/v1/render", '{"version": 1, "objects": [{"mesh": "x"}]}')[0], 422)
        self.assertEqual(self.call("POST", "/v1/compare", json.dumps({"expected": SCENE, "actual": SCENE}))[0], 422)
        self.assertEqual(self.call("GET", "/nowhere")[0], 404)
        status, metrics = self.call("GET", "/metrics")
        self.assertEqual(status, 200)
        text = metrics.decode()
        for family in ("trompe_build_info", "trompe_queue_depth", "trompe_workers_ready", "process_resident_memory_bytes",
                       "trompe_worker_resident_memory_bytes"):
            self.assertIn(f"\n{family}", "\n" + text)
        result = promtool(text)
        self.assertEqual((result.returncode, result.stdout + result.stderr), (0, ""))
        # The linter is live: a counter without the _total suffix fails it.
        broken = text + "# HELP trompe_broken A counter named like a gauge.\n# TYPE trompe_broken counter\ntrompe_broken 1\n"
        self.assertNotEqual(promtool(broken).returncode, 0)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
