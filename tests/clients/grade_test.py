"""clients/examples/grade.py end to end: a generated class (make_class.py) graded by a real service.

usage: grade_test.py TROMPE_BINARY SOURCE_DIR

Thirteen students of examples/shading-modes.json, each with one of make_class.py's twelve
mistakes (the first twice), are graded in batches of five (three requests: the reference is
rendered once per worker and kept). The report must say, for each mistake, what a teacher would:
the unchanged render passes, a shading mode done wrong fails with that object scoring worst, an
image of another size or a file that is not a PNG is an error that fails; and the HTML report
must show every student, thumbnail and heatmap.
"""
import json
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import unittest

TROMPE = os.path.abspath(sys.argv[1])
SOURCE = os.path.abspath(sys.argv[2])
EXAMPLES = os.path.join(SOURCE, "clients", "examples")
sys.path.insert(0, os.path.join(SOURCE, "clients", "python"))
from trompe_client import Client  # noqa: E402


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class GradeReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.port = free_port()
        cls.server = subprocess.Popen([TROMPE, "serve", "--port", str(cls.port), "--workers", "2"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.url = f"http://127.0.0.1:{cls.port}"
        Client(cls.url).wait_ready(30)
        cls.dir = tempfile.mkdtemp(prefix="trompe-grade-")
        scene = os.path.join(SOURCE, "examples", "shading-modes.json")
        students, cls.out = os.path.join(cls.dir, "class"), os.path.join(cls.dir, "report")
        subprocess.run([sys.executable, os.path.join(EXAMPLES, "make_class.py"), scene, "-n", "13", "-o", students, "--url", cls.url],
                       check=True, capture_output=True)
        cls.graded = subprocess.run([sys.executable, os.path.join(EXAMPLES, "grade.py"), scene, students, "-o", cls.out, "--url", cls.url,
                                  "--pass", "psnr>=40", "--pass", "pixels_over_fraction<=0.01", "--batch", "5"],
                                 capture_output=True, text=True)
        with open(os.path.join(students, "mistakes.json")) as f:
            cls.mistakes = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.server.send_signal(signal.SIGINT)
        cls.server.wait(30)

    def report(self):
        with open(os.path.join(self.out, "report.json"), encoding="utf-8") as f:
            return json.load(f)

    def test_the_report_grades_each_mistake_as_a_teacher_would(self):
        self.assertEqual(self.graded.returncode, 0, self.graded.stderr)
        r = self.report()
        by_id = {e["id"]: e for e in r["submissions"]}
        self.assertEqual(sorted(by_id), [f"student-{k:02d}" for k in range(1, 14)])
        for sid, e in by_id.items():
            mistake = self.mistakes[sid]
            with self.subTest(sid=sid, mistake=mistake):
                if mistake == "none":
                    self.assertTrue(e["verdict"]["pass"])
                    self.assertEqual(e["max_abs"], 0)
                    self.assertTrue(all(o["max_abs"] == 0 for o in e["objects"].values()))
                elif mistake in ("not a PNG", "the image 2 pixels too narrow"):
                    self.assertFalse(e["verdict"]["pass"])
                    self.assertIn("not a PNG" if mistake == "not a PNG" else "638×160, expected is 640×160", e["error"]["detail"])
                    self.assertRegex(e["error"]["pointer"], r"^/actual/\d+/png$")
                elif "shading done as" in mistake:
                    # One object's shading wrong: it alone differs, and the verdict fails.
                    wrong = mistake.split()[0]
                    self.assertFalse(e["verdict"]["pass"])
                    differing = sorted(k for k, o in e["objects"].items() if o["max_abs"] > 0)
                    self.assertEqual(differing, [wrong])
                    self.assertEqual(e["objects"][wrong]["pixels"], by_id["student-01"]["objects"][wrong]["pixels"])
                    self.assertLess(e["objects"][wrong]["psnr"], e["psnr"], "the object is worse than the frame it sits in")
                elif mistake.startswith("the light moved"):
                    # A small move of the light: close, and the unlit and normals balls untouched.
                    self.assertGreater(e["psnr"], 40)
                    self.assertEqual(e["objects"]["unlit"]["max_abs"], 0)
                    self.assertEqual(e["objects"]["normals"]["max_abs"], 0)
                else:
                    self.assertFalse(e["verdict"]["pass"], e)
        s = r["summary"]
        self.assertEqual(s["submissions"], 13)
        self.assertEqual(s["errors"], 2)
        self.assertEqual(s["passed"], sum(e["verdict"]["pass"] for e in r["submissions"]))
        self.assertEqual(s["passed"] + s["failed"], 13)
        self.assertIn(f"13 graded: {s['passed']} passed, {s['failed']} failed (2 unreadable)", self.graded.stdout)

    def test_the_html_report_shows_every_student_with_thumbnail_and_heatmap(self):
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        r = self.report()
        for e in r["submissions"]:
            row = re.search(r'<tr class="(\w+)"><td>' + re.escape(e["id"]) + r"</td>(.*?)</tr>", page, re.S)
            self.assertIsNotNone(row, e["id"])
            self.assertEqual(row.group(1), "error" if "error" in e else "pass" if e["verdict"]["pass"] else "fail")
            if "error" not in e:
                self.assertIn(f'src="heatmaps/{e["id"]}.png"', row.group(2))
                self.assertIn(f'src="students/{e["id"]}.png"', row.group(2))
        for src in set(re.findall(r'src="([^"]+)"', page)):
            with open(os.path.join(self.out, src), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", src)
        self.assertIn('src="legend.png"', page)
        self.assertIn("psnr ≥ 40, pixels_over_fraction ≤ 0.01", page)

    def test_conditions_per_object_fail_a_student_whose_frame_passes(self):
        # The light moved 0.15: the frame scores over 45 dB, the Phong ball alone under it.
        out = os.path.join(self.dir, "report-objects")
        run = subprocess.run([sys.executable, os.path.join(EXAMPLES, "grade.py"), os.path.join(SOURCE, "examples", "shading-modes.json"),
                              os.path.join(self.dir, "class"), "-o", out, "--url", self.url, "--pass", "psnr>=45", "--object-pass", "psnr>=45"],
                             capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stderr)
        with open(os.path.join(out, "report.json"), encoding="utf-8") as f:
            by_id = {e["id"]: e for e in json.load(f)["submissions"]}
        moved = by_id["student-10"]
        self.assertEqual(self.mistakes["student-10"], "the light moved 0.15 along x")
        self.assertGreater(moved["psnr"], 45)
        self.assertFalse(moved["verdict"]["pass"])
        self.assertEqual([(f["object"], f["quantity"]) for f in moved["verdict"]["failed"]], [("phong", "psnr")])
        self.assertTrue(by_id["student-01"]["verdict"]["pass"])
        with open(os.path.join(out, "index.html"), encoding="utf-8") as f:
            self.assertIn("phong: psnr", f.read())

    def test_bad_conditions_are_refused_before_any_request(self):
        bad = subprocess.run([sys.executable, os.path.join(EXAMPLES, "grade.py"), "x.json", ".", "--pass", "psnr>>40"],
                             capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("QUANTITY>=NUMBER", bad.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
