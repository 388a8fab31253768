"""Every shell example of the README's "Using it" section, run as written against a real service.

usage: readme_test.py TROMPE_BINARY SOURCE_DIR

Each ```sh block runs in order, in one temporary folder holding a copy of examples/, under
`bash -e -o pipefail`, with only two substitutions: the service's port for 8080 and the binary's
path for build/trompe. Then what the README says each gives is checked: the files written, the
textured render, the 422's pointer, the compare's PSNR, the cache's 200/304/412, the views' parts.
"""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

TROMPE = os.path.abspath(sys.argv[1])
SOURCE = os.path.abspath(sys.argv[2])


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def blocks():
    text = open(os.path.join(SOURCE, "README.md"), encoding="utf-8").read()
    section = text[text.index("\n## Using it"):]
    section = section[:section.index("\n## ", 1)]
    return re.findall(r"```sh\n(.*?)```", section, re.S)


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


class ReadmeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.port = free_port()
        cls.server = subprocess.Popen([TROMPE, "serve", "--port", str(cls.port), "--workers", "2"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 30
        while True:
            try:
                if urllib.request.urlopen(f"http://127.0.0.1:{cls.port}/readyz", timeout=2).status == 200:
                    break
            except OSError:
                if time.time() > deadline:
                    raise
                time.sleep(0.05)
        cls.dir = tempfile.mkdtemp(prefix="trompe-readme-")
        shutil.copytree(os.path.join(SOURCE, "examples"), os.path.join(cls.dir, "examples"))
        cls.outputs = []
        for block in blocks():
            script = (block.replace("localhost:8080", f"localhost:{cls.port}").replace("127.0.0.1:8080", f"127.0.0.1:{cls.port}").replace("build/trompe", TROMPE)
                      .replace("clients/examples/", os.path.join(SOURCE, "clients", "examples") + "/"))
            run = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=cls.dir, capture_output=True, text=True, timeout=300)
            cls.outputs.append((block, run))

    @classmethod
    def tearDownClass(cls):
        cls.server.send_signal(signal.SIGINT)
        cls.server.wait(30)
        shutil.rmtree(cls.dir, ignore_errors=True)

    def file(self, name):
        return os.path.join(self.dir, name)

    def test_every_block_runs_as_written(self):
        self.assertGreaterEqual(len(self.outputs), 4)
        for block, run in self.outputs:
            self.assertEqual(run.returncode, 0, f"{block}\n--- stdout\n{run.stdout[-2000:]}\n--- stderr\n{run.stderr[-2000:]}")

    def test_the_service_examples_give_what_the_readme_says(self):
        out = self.outputs[0][1].stdout
        self.assertTrue(is_png(self.file("out.png")))
        self.assertTrue(is_png(self.file("textured.png")))
        self.assertIn('"png": "data:image/png;base64,', out)
        self.assertIn('"pointer": "/meshes/b/radius"', out)
        self.assertIn("meshes/b/radius is -1, must be in [1e-30, 1e+30]", out)
        self.assertTrue(is_png(self.file("student.png")))
        self.assertRegex(out, r'"psnr":41\.15\d*')
        self.assertIn('"max_abs":34', out)
        # The class: alice (Gouraud) and bob (Phong itself), each with a verdict and the sphere's own score.
        self.assertIn('"submissions":[{"id":"alice","max_abs":34,"objects":{"0":{"index":0,"max_abs":34,"pixels":49916,"psnr":41.15', out)
        self.assertRegex(out, r'"summary":\{"errors":0,"failed":0,"passed":2,"submissions":2\}')
        for probe in ('"openapi": "3.1.0"', '"status": "ok"', '"status": "ready"', "trompe_build_info"):
            self.assertIn(probe, out)

    def test_the_command_line_examples_write_their_files(self):
        run = self.outputs[1][1]
        self.assertTrue(is_png(self.file("modes.png")))
        self.assertTrue(is_png(self.file("toon.png")))
        self.assertTrue(is_png(self.file("out/toon.png")))
        self.assertTrue(is_png(self.file("diff.png")))
        self.assertRegex(run.stdout, r"trompe \d+\.\d+\.\d+")
        self.assertIn('"psnr"', run.stdout)
        self.assertIn("exit status 3: a verdict failed", run.stdout)
        self.assertTrue(is_png(self.file("heat/modes.png")))
        self.assertIn("Exit status: 0 done", run.stdout)
        examples = sorted(f for f in os.listdir(self.file("examples")) if f.endswith(".json"))
        self.assertEqual(sorted(os.listdir(self.file("shard"))), sorted(f[:-5] + ".png" for f in examples[1::4]))

    def test_the_grading_script_grades_a_generated_class(self):
        run = self.outputs[2][1]
        self.assertIn("30 graded: 9 passed, 21 failed (4 unreadable); report/index.html", run.stdout)
        self.assertTrue(os.path.exists(self.file("report/index.html")))

    def test_the_cache_examples_answer_200_304_412(self):
        run = self.outputs[3][1]
        self.assertRegex(run.stdout, r"(?i)etag: \"[0-9a-f]+\"")
        self.assertRegex(run.stdout, r"(?i)content-location: /v1/renders/[0-9a-f]+\.png")
        self.assertEqual(run.stdout.split()[-2:], ["304", "412"])
        with open(self.file("again.png"), "rb") as a, open(self.file("toon.png"), "rb") as b:
            self.assertEqual(a.read(), b.read())

    def test_the_views_examples_give_every_view_and_buffer(self):
        run = self.outputs[4][1]
        self.assertTrue(run.stdout.startswith('{"views": [{"name": "front"') or run.stdout.startswith('{\n  "views"'), run.stdout[:200])
        parts = open(self.file("views.multipart"), "rb").read()
        for name in ("front.color", "front.depth", "front.object_id", "side.color", "side.depth", "side.object_id"):
            self.assertIn(f'name="{name}"'.encode(), parts)
            self.assertTrue(is_png(self.file(f"out.{name}.png")), name)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
