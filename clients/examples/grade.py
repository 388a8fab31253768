#!/usr/bin/python3
"""Grades a folder of student PNGs against a reference scene: a JSON report and an HTML report.

    clients/examples/grade.py REFERENCE.json STUDENTS/ -o REPORT/ [--pass 'psnr>=35' --pass 'pixels_over_fraction<=0.01']
                              [--object-pass 'psnr>=30'] [--metrics psnr,ssim,...] [--mask] [--url http://127.0.0.1:8080] [--batch 32]

Every STUDENTS/*.png (named by its file name without .png) is scored by POST /v1/compare against
the one reference, a batch of submissions per request (the reference renders once; the worker
keeps it for the next batch), with a verdict from the pass conditions, scores per object (keyed
by the objects' names, else their indices), and a heatmap. Writes REPORT/report.json (every
number the service gave, the heatmaps as files), REPORT/index.html (a table: thumbnails of the
submission and its heatmap, verdict and failed conditions, metrics, the worst objects; the
legend; a summary), REPORT/reference.png, REPORT/legend.png, REPORT/students/ and REPORT/heatmaps/.
A file that is not a PNG or has another size is reported as an error and fails. Standard library
only. Exit status: 0 when the report is written, 1 when the service refuses the request (its
problem on stderr) or cannot be reached, 2 for bad arguments.
"""
import argparse
import base64
import html
import json
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from trompe_client import Client, TrompeError  # noqa: E402

CONDITION = re.compile(r"^\s*([a-z_]+)\s*(>=|<=)\s*([-+0-9.eE]+)\s*$")
SHOWN = ["psnr", "ssim", "max_abs", "mean_abs", "tolerant_mean_abs", "pixels_over_fraction"]


def pass_conditions(texts):
    """['psnr>=35', 'pixels_over_fraction<=0.01'] → {"psnr": {"min": 35}, ...}."""
    conditions = {}
    for text in texts:
        m = CONDITION.match(text)
        if not m:
            raise ValueError(f"--pass {text!r}: expected QUANTITY>=NUMBER or QUANTITY<=NUMBER, e.g. psnr>=35")
        quantity, op, number = m.group(1), m.group(2), float(m.group(3))
        conditions.setdefault(quantity, {})["min" if op == ">=" else "max"] = number
    return conditions


def data_uri_bytes(uri):
    return base64.b64decode(uri.split(",", 1)[1])


def fmt(value, digits=3):
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def condition_text(failed):
    bound = f"≥ {failed['min']:g}" if "min" in failed else f"≤ {failed['max']:g}"
    where = f"{failed['object']}: " if "object" in failed else ""
    return f"{where}{failed['quantity']} {fmt(failed['value'])} (needs {bound})"


def write_html(path, report):
    s = report["summary"]
    rows = []
    for e in report["submissions"]:
        verdict = e.get("verdict", {})
        ok = verdict.get("pass")
        status = "error" if "error" in e else ("pass" if ok else "fail" if ok is False else "")
        why = html.escape(e["error"]["detail"]) if "error" in e else "<br>".join(html.escape(condition_text(f)) for f in verdict.get("failed", []))
        student = f'<img src="students/{html.escape(e["file"])}" alt="{html.escape(e["id"])}" loading="lazy">' if e.get("thumbnail") else ""
        heat = f'<img src="{html.escape(e["heatmap"])}" alt="heatmap of {html.escape(e["id"])}" loading="lazy">' if e.get("heatmap") else ""
        metrics = "".join(f"<td>{fmt(e.get(m))}</td>" for m in report["columns"])
        objects = sorted(e.get("objects", {}).items(), key=lambda kv: (kv[1].get("psnr") is None, kv[1].get("psnr") or 0))
        worst = "<br>".join(f"{html.escape(k)} {fmt(v.get('psnr'), 1)} dB" for k, v in objects[:3] if v.get("psnr") is not None) or "—"
        rows.append(f'<tr class="{status}"><td>{html.escape(e["id"])}</td><td class="verdict">{status.upper()}</td><td class="why">{why}</td>'
                    f"<td>{student}</td><td>{heat}</td>{metrics}<td class='worst'>{worst}</td></tr>")
    conditions = ", ".join(html.escape(f"{q} {'≥ %g' % b['min'] if 'min' in b else ''}{' and ' if len(b) == 2 else ''}{'≤ %g' % b['max'] if 'max' in b else ''}")
                           for q, b in report["pass"].items()) or "none (metrics only)"
    if report.get("object_pass"):
        conditions += "; every object: " + ", ".join(html.escape(f"{q} {'≥ %g' % b['min'] if 'min' in b else ''}{' and ' if len(b) == 2 else ''}{'≤ %g' % b['max'] if 'max' in b else ''}")
                                                  for q, b in report["object_pass"].items())
    scored = "the reference's object pixels" if report["mask"] else "every pixel"
    head = "".join(f"<th>{html.escape(m)}</th>" for m in report["columns"])
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>Grades: {html.escape(report['reference'])}</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 1rem; color: #222; }}
table {{ border-collapse: collapse; }} th, td {{ border-bottom: 1px solid #ddd; padding: 4px 8px; text-align: left; vertical-align: middle; }}
img {{ max-width: 160px; max-height: 120px; image-rendering: pixelated; display: block; }}
tr.pass .verdict {{ color: #176917; font-weight: bold; }} tr.fail .verdict, tr.error .verdict {{ color: #b00020; font-weight: bold; }}
.summary span {{ margin-right: 1.5rem; }} .legend img {{ max-width: none; }}
td.why {{ min-width: 18em; }} td.worst {{ white-space: nowrap; }} .scroll {{ overflow-x: auto; }}
</style></head><body>
<h1>Grades: {html.escape(report['reference'])}</h1>
<p class="summary"><span>{s['submissions']} submissions</span><span>{s.get('passed', '—')} passed</span><span>{s.get('failed', '—')} failed</span><span>{s['errors']} unreadable</span></p>
<p>Pass conditions: {conditions}. Threshold for pixels over: {fmt(report['threshold'] * 255, 1)} levels. Pixels scored: {scored}.</p>
<figure class="legend"><img src="reference.png" alt="the reference render" style="max-width: 320px"><figcaption>The reference, rendered by {html.escape(report['service'])}</figcaption></figure>
<figure class="legend"><img src="legend.png" alt="heatmap legend"><figcaption>Heatmap: the largest channel difference d in levels: black at 0, red at 16, yellow from 32; dark blue outside the mask</figcaption></figure>
<div class="scroll"><table><thead><tr><th>submission</th><th>verdict</th><th>why</th><th>image</th><th>heatmap</th>{head}<th>worst objects</th></tr></thead>
<tbody>
{chr(10).join(rows)}
</tbody></table></div>
</body></html>
"""
    with open(path, "w", encoding="utf-8") as f:
        f.write(page)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", help="the reference scene (JSON)")
    ap.add_argument("students", help="a folder of PNGs, one per student")
    ap.add_argument("-o", "--out", default="report", help="the report's folder (created)")
    ap.add_argument("--pass", dest="conditions", action="append", default=[], metavar="COND",
                    help="a pass condition, QUANTITY>=N or QUANTITY<=N (a metric or pixels_over_fraction); repeatable")
    ap.add_argument("--object-pass", dest="object_conditions", action="append", default=[], metavar="COND",
                    help="a condition every object of the reference must meet on its own scores, as --pass; repeatable")
    ap.add_argument("--metrics", default="rmse,psnr,ssim,max_abs,mean_abs,tolerant_mean_abs,pixels_over")
    ap.add_argument("--mask", action="store_true", help="score only the reference's object pixels")
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--batch", type=int, default=32, help="submissions per request, 1..256 (default 32)")
    args = ap.parse_args()
    try:
        conditions = pass_conditions(args.conditions)
        object_conditions = pass_conditions(args.object_conditions)
    except ValueError as e:
        ap.error(str(e))
    if not 1 <= args.batch <= 256:
        ap.error("--batch must be in 1..256")
    if not os.path.isdir(args.students):
        ap.error(f"{args.students} is not a folder")
    try:
        with open(args.reference, encoding="utf-8") as f:
            scene = json.load(f)
    except (OSError, ValueError) as e:
        ap.error(f"cannot read the reference scene {args.reference}: {e}")
    files = sorted(f for f in os.listdir(args.students) if f.endswith(".png"))
    if not files:
        ap.error(f"no .png files in {args.students}")
    trompe = Client(args.url)
    for sub in ("students", "heatmaps"):
        os.makedirs(os.path.join(args.out, sub), exist_ok=True)
    metrics = [m for m in args.metrics.split(",") if m]
    report = {"reference": os.path.basename(args.reference), "service": args.url, "pass": conditions, "object_pass": object_conditions, "mask": args.mask,
              "columns": [m for m in SHOWN if m in metrics or m in conditions], "submissions": []}
    try:
        with open(os.path.join(args.out, "reference.png"), "wb") as f:
            f.write(trompe.render(scene))
        for start in range(0, len(files), args.batch):
            batch = files[start:start + args.batch]
            pngs, readable = {}, set()
            for name in batch:
                with open(os.path.join(args.students, name), "rb") as f:
                    data = f.read()
                # The service reads the PNG; a file that is not one is still sent, as text it refuses.
                if data[:8] == b"\x89PNG\r\n\x1a\n":
                    readable.add(name)
                pngs[name[:-4]] = data if name in readable else "data:image/png;base64," + base64.b64encode(data).decode()
            answer = trompe.grade(scene, pngs, pass_conditions=conditions or None, metrics=metrics, mask=args.mask,
                                  heatmap=True, objects=True, legend=start == 0, object_pass_conditions=object_conditions or None)
            if start == 0:
                report["threshold"], report["legend"] = answer["threshold"], answer["legend"]
                with open(os.path.join(args.out, "legend.png"), "wb") as f:
                    f.write(data_uri_bytes(answer["legend"].pop("png")))
            for name, entry in zip(batch, answer["submissions"]):
                entry["file"] = name
                entry["thumbnail"] = name in readable  # a browser can show it
                shutil.copyfile(os.path.join(args.students, name), os.path.join(args.out, "students", name))
                if "heatmap" in entry:
                    heat = os.path.join("heatmaps", entry["id"] + ".png")
                    with open(os.path.join(args.out, heat), "wb") as f:
                        f.write(data_uri_bytes(entry["heatmap"]))
                    entry["heatmap"] = heat
                report["submissions"].append(entry)
    except TrompeError as e:
        print(f"grade.py: the service refused: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # no service there (connection refused, timeout)
        print(f"grade.py: cannot reach the service at {args.url}: {e}", file=sys.stderr)
        return 1
    subs = report["submissions"]
    report["summary"] = {"submissions": len(subs), "errors": sum("error" in e for e in subs)}
    if conditions or object_conditions:
        report["summary"]["passed"] = sum(e["verdict"]["pass"] for e in subs)
        report["summary"]["failed"] = len(subs) - report["summary"]["passed"]
    with open(os.path.join(args.out, "report.json"), "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1, ensure_ascii=False)
    write_html(os.path.join(args.out, "index.html"), report)
    s = report["summary"]
    print(f"{s['submissions']} graded: {s.get('passed', '-')} passed, {s.get('failed', '-')} failed ({s['errors']} unreadable); "
          f"{os.path.join(args.out, 'index.html')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
