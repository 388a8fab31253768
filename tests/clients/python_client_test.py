"""clients/python/trompe_client.py against a real `trompe serve`.

usage: python_client_test.py TROMPE_BINARY SOURCE_DIR
"""

import base64
import email
import email.policy
import hashlib
import http.server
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
import zlib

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
        score = self.trompe.compare(png, gouraud, metrics=["psnr", "max_abs"], heatmap=True)
        # An opaque PNG's alpha cannot mask the objects: 422 at /mask, not a silent whole frame.
        with self.assertRaises(TrompeError) as opaque:
            self.trompe.compare(png, gouraud, mask=True)
        self.assertEqual((opaque.exception.status, opaque.exception.pointer), (422, "/mask"))
        # A verdict from pass conditions: Gouraud against Phong passes 20 dB and fails 60 dB.
        graded = self.trompe.compare(scene, gouraud, pass_conditions={"psnr": {"min": 20}})
        self.assertEqual(graded["verdict"], {"pass": True, "failed": []})
        strict = self.trompe.compare(scene, gouraud, pass_conditions={"psnr": {"min": 60}})
        self.assertFalse(strict["verdict"]["pass"])
        self.assertEqual(strict["verdict"]["failed"], [{"quantity": "psnr", "value": strict["psnr"], "min": 60}])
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

    def test_grade_a_class_with_verdicts_scores_per_object_and_masks(self):
        scene = small_scene(48)
        scene["objects"][0]["name"] = "ball"
        phong, gouraud = self.trompe.render(scene), self.trompe.render(small_scene(48, "gouraud"))
        graded = self.trompe.grade(scene, {"ann": phong, "bo": gouraud, "cy": self.trompe.render(small_scene(40))},
                                   pass_conditions={"psnr": {"min": 60}}, objects=True, metrics=["psnr", "max_abs"], legend=True)
        ann, bo, cy = graded["submissions"]
        self.assertEqual([ann["id"], bo["id"], cy["id"]], ["ann", "bo", "cy"])
        self.assertEqual((ann["verdict"]["pass"], bo["verdict"]["pass"], cy["verdict"]["pass"]), (True, False, False))
        self.assertEqual(cy["error"]["pointer"], "/actual/2/png")
        self.assertEqual(graded["summary"], {"submissions": 3, "errors": 1, "passed": 1, "failed": 2})
        self.assertEqual(ann["objects"]["ball"]["max_abs"], 0)
        self.assertGreater(bo["objects"]["ball"]["max_abs"], 0)
        self.assertEqual(graded["legend"]["scale"], 8)
        # Each mask form reaches the service: the object by name, by index, and a mask PNG.
        by_name = self.trompe.compare(scene, gouraud, mask=["ball"], metrics=["psnr"])
        self.assertEqual(by_name, self.trompe.compare(scene, gouraud, mask=[0], metrics=["psnr"]))
        self.assertEqual((by_name["pixels"], by_name["psnr"]), (bo["objects"]["ball"]["pixels"], bo["objects"]["ball"]["psnr"]))
        everything = self.trompe.compare(scene, gouraud, mask=self.trompe.render(dict(scene, materials={"blue": {"diffuse": [1, 1, 1], "ambient": [1, 1, 1]}},
                                                                                   lights=[{"type": "ambient", "color": [1, 1, 1]}])), metrics=["psnr"])
        self.assertEqual(everything["pixels"], by_name["pixels"], "a white sphere on black masks the sphere")
        strict = self.trompe.grade(scene, {"bo": gouraud}, metrics=["max_abs"], object_pass_conditions={"max_abs": {"max": 0}})
        self.assertEqual(strict["submissions"][0]["verdict"]["failed"][0]["object"], "ball")
        listed = self.trompe.grade(phong, [phong, gouraud], metrics=["max_abs"])
        self.assertEqual([e["id"] for e in listed["submissions"]], ["0", "1"])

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


def decode_png(png):
    """(width, height, channels, bit depth, samples row-major) of a non-interlaced PNG, by hand."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    at, idat, chunks = 8, b"", []
    while at < len(png):
        length, kind = struct.unpack(">I4s", png[at:at + 8])
        data = png[at + 8:at + 8 + length]
        chunks.append(kind)
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", data[:10])
        elif kind == b"IDAT":
            idat += data
        at += 12 + length
    channels = {0: 1, 2: 3, 6: 4}[colour]
    bpp = channels * depth // 8
    stride = width * bpp
    raw, rows, above = zlib.decompress(idat), [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = above[i], above[i - bpp] if i >= bpp else 0
            p = a + b - c
            predictor = [0, a, b, (a + b) // 2, a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else b if abs(p - b) <= abs(p - c) else c][kind]
            line[i] = (line[i] + predictor) & 255
        rows.append(bytes(line))
        above = line
    data = b"".join(rows)
    samples = struct.unpack(f">{len(data) // 2}H", data) if depth == 16 else tuple(data)
    return width, height, channels, depth, samples, chunks


def views_scene():
    """Two views (a perspective front, an orthographic side) and every buffer, colour second."""
    return {
        "version": 1.1,
        "output": {"width": 40, "height": 30, "buffers": ["depth", "color", "normal", "object_id"]},
        "views": [{"name": "front", "camera": {"eye": [0, 0, 5]}},
                  {"name": "side", "camera": {"type": "orthographic", "eye": [5, 0, 0], "height": 3}}],
        "materials": {"r": {"diffuse": [0.8, 0.2, 0.2], "specular": [1, 1, 1]}},
        "meshes": {"b": {"primitive": "sphere", "slices": 24, "stacks": 12}, "c": {"primitive": "cube", "size": 0.6}},
        "objects": [{"mesh": "c", "visible": False}, {"mesh": "b", "material": "r"},
                    {"mesh": "c", "shading": "flat", "transform": {"translate": [0, 0, 1.2]}}],
    }


def post(url, body, accept):
    request = urllib.request.Request(url + "/v1/render", data=json.dumps(body).encode(), method="POST",
                                     headers={"Content-Type": "application/json", "Accept": accept})
    with urllib.request.urlopen(request) as answer:
        return dict(answer.headers.items()), answer.read()


def parse_multipart(headers, body):
    """The parts of a multipart/mixed answer, read by Python's email package: [(name, headers, bytes)]."""
    message = email.message_from_bytes(f"Content-Type: {headers['Content-Type']}\r\n\r\n".encode() + body, policy=email.policy.HTTP)
    assert message.is_multipart()
    return [(part.get_param("name", header="content-disposition"), part, part.get_payload(decode=True)) for part in message.iter_parts()]


class ViewsTest(unittest.TestCase):
    """Format 1.1: several views and extra buffers, as JSON and as multipart/mixed."""

    @classmethod
    def setUpClass(cls):
        cls.server = Server("--workers", "1")
        cls.trompe = Client(cls.server.url)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def test_multipart_and_json_carry_the_same_images_in_view_then_buffer_order(self):
        scene = views_scene()
        head, body = post(self.server.url, scene, "multipart/mixed")
        self.assertTrue(head["Content-Type"].startswith("multipart/mixed; boundary="))
        parts = parse_multipart(head, body)
        names = [n for n, _, _ in parts]
        self.assertEqual(names, [f"{v}.{b}" for v in ("front", "side") for b in ("depth", "color", "normal", "object_id")])
        for name, part, png in parts:
            self.assertEqual(part.get_content_type(), "image/png")
            self.assertEqual(part.get_filename(), name + ".png")
            self.assertEqual(png_size(png), (40, 30))
        jhead, jbody = post(self.server.url, scene, "application/json")
        answer = json.loads(jbody)
        self.assertEqual([v["name"] for v in answer["views"]], ["front", "side"])
        for view in answer["views"]:
            self.assertEqual(list(view["images"]), ["depth", "color", "normal", "object_id"], "buffers in the order asked")
            for buffer, uri in view["images"].items():
                png = dict((n, p) for n, _, p in parts)[view["name"] + "." + buffer]
                self.assertEqual(base64.b64decode(uri.split(",", 1)[1]), png)
            near = [p["X-Near"] for n, p, _ in parts if n.startswith(view["name"] + ".")]
            self.assertEqual({float(x) for x in near}, {view["stats"]["near"]})
        # The sphere (radius 1) and the cube in front of it, from z = 5: near by the format's auto rule.
        front = answer["views"][0]["stats"]
        self.assertAlmostEqual(front["near"], (5 - 1.5) * 0.99, places=6)  # bounds of float vertices
        self.assertAlmostEqual(front["far"], 6 * 1.01, places=6)
        self.assertNotEqual(head["ETag"], jhead["ETag"], "each representation has its ETag")
        # Ties and no Accept go to JSON; image/png alone is refused, naming the two types.
        self.assertTrue(post(self.server.url, scene, "*/*")[0]["Content-Type"].startswith("application/json"))
        with self.assertRaises(urllib.error.HTTPError) as refused:
            post(self.server.url, scene, "image/png")
        self.assertEqual(refused.exception.code, 406)
        detail = json.loads(refused.exception.read())["detail"]
        self.assertIn("application/json", detail)
        self.assertIn("multipart/mixed", detail)

    def test_each_view_is_the_scene_rendered_with_that_camera_alone(self):
        scene = views_scene()
        rendered = self.trompe.render_views(scene)
        self.assertEqual(rendered, self.trompe.render_views(scene, via="json"), "the client reads both answers alike")
        for view in scene["views"]:
            alone = dict(scene, camera=view["camera"])
            del alone["views"]
            alone["output"] = dict(scene["output"])
            for buffer in scene["output"]["buffers"]:
                alone["output"]["buffers"] = [buffer]
                single = self.trompe.render_views(alone)["default"]
                self.assertEqual(single["images"][buffer], rendered[view["name"]]["images"][buffer], f"{view['name']}.{buffer}")
        # A single colour image keeps the version 1 answers.
        plain = dict(scene, camera=scene["views"][0]["camera"], output={"width": 40, "height": 30})
        del plain["views"]
        self.assertEqual(self.trompe.render(plain), rendered["front"]["images"]["color"])

    def test_the_buffers_hold_what_the_format_says(self):
        images = self.trompe.render_views(views_scene())["front"]["images"]
        w, h, c, depth, ids, chunks = decode_png(images["object_id"])
        self.assertEqual((w, h, c, depth), (40, 30, 1, 16))
        self.assertNotIn(b"gAMA", chunks)
        self.assertNotIn(b"sRGB", chunks)
        self.assertEqual(ids[0], 0, "the background is 0")
        self.assertEqual(ids[15 * 40 + 20], 3, "objects[2], the cube in front, is 3")
        self.assertEqual(ids[15 * 40 + 25], 2, "the sphere beside it is 2")
        self.assertNotIn(1, ids, "the invisible objects[0] is nowhere")
        _, _, _, _, z, _ = decode_png(images["depth"])
        self.assertEqual(z[0], 65535, "the background is 65535")
        near, far = (5 - 1.5) * 0.99, 6 * 1.01
        # The cube's front face, at view depth 5 − 1.5 = 3.5.
        self.assertLessEqual(abs(z[15 * 40 + 20] - (65535 * (3.5 - near) / (far - near) + 0.5) // 1), 1)
        _, _, c, _, n, _ = decode_png(images["normal"])
        self.assertEqual(c, 3)
        self.assertEqual(n[0:3], (0, 0, 0), "the background is 0")
        centre = n[3 * (15 * 40 + 20):3 * (15 * 40 + 20) + 3]
        self.assertEqual(centre, (32768, 32768, 65535), "the cube's face looks at the camera: N = (0, 0, 1)")

    def test_repeats_come_from_the_cache_and_each_part_from_its_address(self):
        scene = views_scene()
        scene["output"]["width"] = 24
        first_head, first = post(self.server.url, scene, "multipart/mixed")
        again_head, again = post(self.server.url, scene, "multipart/mixed")
        self.assertEqual((first_head["X-Cache"], again_head["X-Cache"]), ("miss", "hit"))
        self.assertEqual(first, again, "the same scene gives the same bytes")
        for name, part, png in parse_multipart(again_head, again):
            with urllib.request.urlopen(self.server.url + part["Content-Location"]) as answer:
                self.assertEqual(answer.read(), png, name)
        json_head, _ = post(self.server.url, scene, "application/json")
        self.assertIn('rel="item"', json_head["Link"])

    def test_the_cli_writes_one_file_per_view_and_buffer(self):
        scene = views_scene()
        parts = dict((n, p) for n, _, p in parse_multipart(*post(self.server.url, scene, "multipart/mixed")))
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "turn.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            subprocess.run([TROMPE, "render", path, "-o", os.path.join(d, "out.png")], check=True, stderr=subprocess.DEVNULL)
            subprocess.run([TROMPE, "render", path, "-o", os.path.join(d, "dir") + "/"], check=True, stderr=subprocess.DEVNULL)
            for name, png in parts.items():
                with open(os.path.join(d, f"out.{name}.png"), "rb") as f:
                    self.assertEqual(f.read(), png, name)
                with open(os.path.join(d, "dir", f"turn.{name}.png"), "rb") as f:
                    self.assertEqual(f.read(), png, name)
            self.assertNotEqual(subprocess.run([TROMPE, "render", path, "-o", "-"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode, 0)


class TurntableExampleTest(unittest.TestCase):
    def test_the_turntable_script_writes_every_view_and_buffer(self):
        server = Server("--workers", "1")
        try:
            with tempfile.TemporaryDirectory() as d:
                script = os.path.join(SOURCE, "clients", "examples", "turntable.py")
                run = subprocess.run(["/usr/bin/python3", script, os.path.join(SOURCE, "examples", "house.json"), "-n", "3", "-o", d,
                                      "--buffers", "color,object_id", "--url", server.url], capture_output=True, text=True)
                self.assertEqual(run.returncode, 0, run.stderr)
                names = sorted(os.listdir(d))
                self.assertEqual(names, sorted(f"house.turn{k:02d}.{b}.png" for k in range(3) for b in ("color", "object_id")))
                images = set()
                for k in range(3):
                    with open(os.path.join(d, f"house.turn{k:02d}.color.png"), "rb") as f:
                        images.add(f.read())
                self.assertEqual(len(images), 3, "three different cameras")
                bad = subprocess.run(["/usr/bin/python3", script, os.path.join(SOURCE, "examples", "house.json"), "-n", "65", "-o", d,
                                      "--url", server.url], capture_output=True, text=True)
                self.assertEqual(bad.returncode, 1)
                self.assertIn("/views/64", bad.stderr)
        finally:
            server.stop()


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


class SceneHashTest(unittest.TestCase):
    """Every POST carries X-Trompe-Scene-Hash, the SHA-256 of its body: the key by which a load
    balancer sends identical scenes to the same instance (deploy/scale-out/)."""

    def test_every_post_carries_the_hash_of_its_body(self):
        seen = []

        class Capture(http.server.BaseHTTPRequestHandler):
            def do_POST(self):
                body = self.rfile.read(int(self.headers["Content-Length"]))
                seen.append((self.headers.get("X-Trompe-Scene-Hash"), body))
                answer = b'{"title": "captured"}'
                self.send_response(422)
                self.send_header("Content-Type", "application/problem+json")
                self.send_header("Content-Length", str(len(answer)))
                self.end_headers()
                self.wfile.write(answer)

            def log_message(self, *args):
                pass

        capture = http.server.HTTPServer(("127.0.0.1", 0), Capture)
        threading.Thread(target=capture.serve_forever, daemon=True).start()
        try:
            client = Client(f"http://127.0.0.1:{capture.server_address[1]}", retries=0)
            for call in (lambda: client.render(small_scene(8)), lambda: client.render_views(small_scene(8)),
                         lambda: client.compare(small_scene(8), b"\x89PNG\r\n\x1a\n")):
                with self.assertRaises(TrompeError):
                    call()
            self.assertEqual(len(seen), 3)
            for hash_, body in seen:
                self.assertEqual(hash_, hashlib.sha256(body).hexdigest())
        finally:
            capture.shutdown()


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
