#!/usr/bin/python3
"""bench/scaling.py [--runs N]: how Trompe's stages scale in triangles (a Phong sphere of 4k to 1M
triangles at 512²) and in pixels (the 64×32 sphere at 256² to 4096²), each beside the minimal
direct EGL render of the same sphere in the same process (bench/stage-timings; the minimal one culls
back faces as Trompe does for a closed sphere, so the draws compare like for like), with the
log-log slope of each stage's time."""
import argparse, math, os, re, subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STAGES = ("upload", "draw", "readback", "encode", "total")


def run(runs, size, slices):
    out = subprocess.run([os.path.join(ROOT, "build", "bench", "stage-timings"), "--runs", str(runs), "--size", str(size), "--slices", str(slices),
                          "--minimal-culls", "--stages-only"], capture_output=True, text=True, check=True).stdout
    ours, minimal = {}, {}
    for line in out.splitlines():
        m = re.match(r"\s+(\w+)\s+([\d.]+)\s+([\d.]+)\s+([\d.-]+)\s+([\d.-]+)", line)
        if m and m.group(1) in STAGES:
            ours[m.group(1)] = float(m.group(2))
            minimal[m.group(1)] = float(m.group(4)) if m.group(4) != "-" else None
    return ours, minimal


def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(max(y, 1e-6)) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def table(title, unit, points):
    print(f"\n{title}")
    print(f"  {unit:>10} " + " ".join(f"{s:>9}" for s in STAGES) + f" {'min.draw':>9} {'min.total':>9} {'draw/min':>9}")
    for x, (ours, minimal) in points:
        print(f"  {x:>10} " + " ".join(f"{ours[s]:9.2f}" for s in STAGES) + f" {minimal['draw']:9.2f} {minimal['total']:9.2f} {ours['draw'] / minimal['draw']:9.2f}")
    xs = [x for x, _ in points]
    print(f"  {'slope':>10} " + " ".join(f"{slope(xs, [p[0][s] for _, p in points]):9.2f}" for s in STAGES) +
          f" {slope(xs, [p[1]['draw'] for _, p in points]):9.2f} {slope(xs, [p[1]['total'] for _, p in points]):9.2f}")


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--runs", type=int, default=15)
    args = p.parse_args()
    print("ms, medians; 'min.' = the minimal EGL render in the same run (its total has no encode); slope = d log t / d log x")
    tris = []
    for slices in (64, 128, 256, 512, 1024):
        triangles = 2 * slices * (slices // 2) - 2 * slices
        tris.append((triangles, run(args.runs, 512, slices)))
    table("triangles, at 512²:", "triangles", tris)
    pixels = []
    for size in (256, 512, 1024, 2048, 4096):
        pixels.append((size * size, run(max(3, args.runs // (1 if size <= 1024 else 3)), size, 64)))
    table("pixels, the 64×32 sphere:", "pixels", pixels)


if __name__ == "__main__":
    main()
