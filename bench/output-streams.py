#!/usr/bin/python3
"""output-streams.py [--rounds R] [--runs N]: each kind of output of bench/output-kinds as a stream
of that kind alone, in a process of its own (`output-kinds --kind K`), as a worker serving one
kind runs it; the kinds' processes alternate, R rounds, so that each sees the same machine. Prints
each kind's median sum (draw + readback + encode) over the rounds and its ratio to the linear
opaque stream of the same sample count, round by round (median, min-max). The issue's goal: ≤ 1.1×."""
import argparse, os, re, statistics, subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(ROOT, "build", "bench", "output-kinds")
ROW = re.compile(r"^  (\S.*?)\s+([14])\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+(\d+)\s+([\d.]+)$")


def stream(kind, runs):
    env = dict(os.environ, LP_NUM_THREADS=os.environ.get("LP_NUM_THREADS", "0"))
    out = subprocess.run([BINARY, "--runs", str(runs), "--kind", str(kind)], env=env, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        m = ROW.match(line)
        if m:
            return m.group(1), int(m.group(2)), [float(m.group(i)) for i in (3, 4, 5, 6)]
    raise SystemExit(f"output-kinds --kind {kind} printed no row:\n{out}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--runs", type=int, default=100)
    args = ap.parse_args()
    rows = {}  # kind -> (name, samples, [[draw, readback, encode, sum] per round])
    for _ in range(args.rounds):
        for kind in range(8):
            name, samples, figures = stream(kind, args.runs)
            rows.setdefault(kind, (name, samples, []))[2].append(figures)
    print(f"S1's sphere at 512², each kind a stream of its own in its own process ({args.runs} frames, medians), "
          f"{args.rounds} rounds alternated; LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', '0')}\n")
    print(f"  {'output':28s} {'samples':>7s} {'draw':>6s} {'readback':>8s} {'encode':>6s} {'sum':>6s}  × linear opaque (median, min-max of rounds)")
    for kind, (name, samples, rounds) in rows.items():
        base = rows[0 if samples == 1 else 4][2]
        ratios = [r[3] / b[3] for r, b in zip(rounds, base)]
        med = [statistics.median(r[i] for r in rounds) for i in range(4)]
        print(f"  {name:28s} {samples:7d} {med[0]:6.2f} {med[1]:8.2f} {med[2]:6.2f} {med[3]:6.2f}  "
              f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})")


if __name__ == "__main__":
    main()
