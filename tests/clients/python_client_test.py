"""clients/python/trompe_client.py against a real `trompe serve`.

usage: python_client_test.py TROMPE_BINARY SOURCE_DIR
"""

import base64
import json
import signal
import os
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.error
import urllib.request

TROMPE = sys.argv[1]
SOURCE = sys.argv[2]
sys.path.insert(0, os.path.join(SOURCE, "clients", "python"))

from trompe_client import Client, TrompeError, png_data_uri  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """build/trompe serve on a free loopback port, stopped with SIGTERM."""

    def __init__(self, *flags):
        self.port = free_port()
        env = dict(os.environ, TROMPE_TEST_HOOKS="1")
        self.process = subprocess.Popen([TROMPE, "serve", "--port", str(self.port), *flags], env=env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.url = f"http://127.0.0.1:{self.port}"
        Client(self.url).wait_ready(30)

    def stop(self):
        self.process.send_signal(signal.SIGINT)  # no drain grace
        self.process.wait(30)

    def in_flight(self):
        with urllib.request.urlopen(self.url + "/metrics") as answer:
            for line in answer.read().decode().splitlines():
                if line.startswith("trompe_jobs_in_flight "):
                    return int(float(line.split()[1]))
        return -1


def png_size(png):
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "a PNG signature"
    assert png[12:16] == b"IHDR"
    return struct.unpack(">II", png[16:24])


def small_scene(size, shading="phong", radius=1):
    return {
        "version": 1,
        "output": {"width": size, "height": size},
        "shading": shading,
        "materials": {"blue": {"diffuse": [0.2, 0.3, 0.9], "specular": [1, 1, 1]}},
        "meshes": {"b": {"primitive": "sphere", "radius": radius, "slices": 16, "stacks": 8}},
        "objects": [{"mesh": "b", "material": "blue"}],
    }


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = Server("--workers", "2")
        cls.trompe = Client(cls.server.url)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_render_gives_the_bytes_the_cli_gives(self):
        scene = self.trompe.example("phong-sphere")
        png = self.trompe.render(scene)
        self.assertEqual(png_size(png), (512, 512))
        self.assertIn("ETag", self.trompe.last_headers)
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "scene.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            subprocess.run([TROMPE, "render", path, "-o", os.path.join(d, "cli.png")], check=True, stderr=subprocess.DEVNULL)
            with open(os.path.join(d, "cli.png"), "rb") as f:
                self.assertEqual(f.read(), png, "the same scene gives the same bytes")
        # The scene as text is sent as it is.
        self.assertEqual(self.trompe.render(json.dumps(scene, indent=2)), png)

    def test_render_json_carries_the_same_png(self):
        scene = small_scene(24)
        answer = self.trompe.render_json(scene)
        self.assertTrue(answer["png"].startswith("data:image/png;base64,"))
        self.assertEqual(base64.b64decode(answer["png"].split(",", 1)[1]), self.trompe.render(scene))
        self.assertIn("stats", answer)

    def test_request_id_is_sent(self):
        self.trompe.render(small_scene(8), request_id="grader-42")
        self.assertEqual(self.trompe.last_headers.get("X-Request-Id"), "grader-42")

    def test_compare_against_a_scene_and_a_png(self):
        scene = small_scene(48)
        png = self.trompe.render(scene)
        same = self.trompe.compare(scene, png)
        self.assertEqual(same["rmse"], 0)
        self.assertIsNone(same["psnr"], "psnr is null when the images are identical")
        self.assertEqual(same["max_abs"], 0)
        gouraud = self.trompe.render(small_scene(48, "gouraud"))
        score = self.trompe.compare(png, gouraud, metrics=["psnr", "max_abs"], mask=True, heatmap=True)
        self.assertGreater(score["max_abs"], 0)
        self.assertGreater(score["psnr"], 20)
        self.assertNotIn("rmse", score, "only the metrics asked for")
        self.assertEqual(png_size(base64.b64decode(score["heatmap"].split(",", 1)[1])), (48, 48))
        # The threshold reaches the service: half a level above the largest difference counts
        # nothing, half a level below counts at least the pixel with it, 0 counts every changed pixel.
        worst = self.trompe.compare(png, gouraud, metrics=["max_abs"])["max_abs"]
        above = self.trompe.compare(png, gouraud, metrics=["pixels_over"], threshold=(worst + 0.5) / 255)
        below = self.trompe.compare(png, gouraud, metrics=["pixels_over"], threshold=(worst - 0.5) / 255)
        every = self.trompe.compare(png, gouraud, metrics=["pixels_over"], threshold=0)
        self.assertEqual(above["pixels_over"], 0)
        self.assertGreaterEqual(below["pixels_over"], 1)
        self.assertGreater(every["pixels_over"], below["pixels_over"])
        with self.assertRaises(TrompeError) as bigger:
            self.trompe.compare(scene, self.trompe.render(small_scene(40)))
        self.assertEqual((bigger.exception.status, bigger.exception.pointer), (422, "/actual"))
        with self.assertRaises(ValueError):
            self.trompe.compare(scene, b"GIF89a not a png")

    def test_problems_are_raised_with_their_pointers(self):
        bad = small_scene(16, radius=-1)
        bad["objects"].append({"mesh": "nothing"})
        with self.assertRaises(TrompeError) as caught:
            self.trompe.render(bad)
        e = caught.exception
        self.assertEqual(e.status, 422)
        self.assertEqual(e.pointer, "/meshes/b/radius")
        self.assertEqual([p["pointer"] for p in e.errors], ["/meshes/b/radius", "/objects/1/mesh"])
        self.assertIn("/meshes/b/radius", str(e))
        with self.assertRaises(TrompeError) as syntax:
            self.trompe.render('{"version": 1,')
        self.assertEqual(syntax.exception.status, 400)
        self.assertIsNotNone(syntax.exception.offset)
        with self.assertRaises(ValueError):
            self.trompe.render(dict(small_scene(16), extras=float("nan")))
        with self.assertRaises(TrompeError) as missing:
            self.trompe.example("no-such-example")
        self.assertEqual(missing.exception.status, 404)
        self.assertEqual(png_size(self.trompe.render(small_scene(16))), (16, 16), "and the next request is served")

    def test_documents_and_probes(self):
        self.assertIn("$schema", self.trompe.schema())
        self.assertTrue(self.trompe.openapi()["openapi"].startswith("3.1"))
        self.assertIn("phong-sphere", [e["name"] for e in self.trompe.examples()])
        self.assertTrue(self.trompe.healthy())
        self.assertTrue(self.trompe.ready())
        self.assertFalse(Client(f"http://127.0.0.1:{free_port()}", timeout=2).healthy(), "nothing listens there")

    def test_png_data_uri(self):
        self.assertEqual(png_data_uri(b"\x89PNG\r\n\x1a\nxyz"), "data:image/png;base64," + base64.b64encode(b"\x89PNG\r\n\x1a\nxyz").decode())
        self.assertEqual(png_data_uri("data:image/png;base64,AAAA"), "data:image/png;base64,AAAA")
        with self.assertRaises(ValueError):
            png_data_uri("/etc/passwd")


class RetryTest(unittest.TestCase):
    def test_a_full_queue_is_retried_after_retry_after_then_raised(self):
        server = Server("--workers", "1", "--queue", "1", "--deadline-ms", "1500")
        try:
            def hang():
                request = urllib.request.Request(server.url + "/v1/render", data=json.dumps(small_scene(8)).encode(), method="POST",
                                                 headers={"Content-Type": "application/json", "X-Trompe-Test": "hang"})
                try:
                    urllib.request.urlopen(request)
                except urllib.error.HTTPError:
                    pass  # 504, by design

            hung = []
            for expected in (1, 2):  # one running, one queued: the queue is full
                hung.append(threading.Thread(target=hang))
                hung[-1].start()
                deadline = time.monotonic() + 10
                while server.in_flight() != expected and time.monotonic() < deadline:
                    time.sleep(0.01)
                self.assertEqual(server.in_flight(), expected)
            waits = []
            trompe = Client(server.url, retries=2, sleep=waits.append)
            with self.assertRaises(TrompeError) as caught:
                trompe.render(small_scene(8))
            self.assertEqual(caught.exception.status, 503)
            self.assertEqual(caught.exception.retry_after, 1.0)
            self.assertEqual(waits, [1.0, 1.0], "two retries, each after the Retry-After")
            for t in hung:
                t.join()
            self.assertEqual(png_size(Client(server.url, retries=0).render(small_scene(8))), (8, 8))
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
