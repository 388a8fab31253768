#!/usr/bin/env bash
# bench/handoff.sh [N]: the HTTP and worker hand-off of S1 (../shared/bench/s1.json) with a C client:
# N requests over one keep-alive connection by one curl process, each one's time_total less the
# worker's stages in its Server-Timing header (parse, upload, draw, readback, encode); medians,
# the first 5 left out; beside it, in the same run, the floor of the two round trips it makes
# (build/bench/round-trip: TCP client-server, Unix server-worker, with S1's sizes and a 4 ms render
# between), and where the rest goes by curl's own timestamps (connect/pretransfer, first byte,
# last byte). bench/s1.py measures the same with a Python client, whose own cost is in it.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-100}
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
dir=$(mktemp -d)
build/trompe serve --port "$port" --response-cache 0 2>"$dir/serve.log" &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null || true; rm -rf "$dir"' EXIT
for _ in $(seq 100); do curl -sf "localhost:$port/readyz" >/dev/null && break; sleep 0.1; done
args=()
for i in $(seq "$n"); do
  [ "$i" -gt 1 ] && args+=(--next)
  args+=(-s -o /dev/null -D "$dir/h$i" -w '%{time_total} %{time_pretransfer} %{time_starttransfer}\n' -H 'Content-Type: application/json' --data-binary @../shared/bench/s1.json "http://127.0.0.1:$port/v1/render")
done
curl "${args[@]}" >"$dir/times"
/usr/bin/python3 - "$dir" "$n" <<'PY'
import re, statistics, sys
d, n = sys.argv[1], int(sys.argv[2])
rows = [[float(x) * 1000 for x in line.split()] for line in open(f"{d}/times").read().splitlines()]
total = [r[0] for r in rows]
pre = [r[1] for r in rows][5:]
first = [r[2] for r in rows][5:]
stages = []
for i in range(1, n + 1):
    header = re.search(r"^Server-Timing: (.*)$", open(f"{d}/h{i}").read(), re.I | re.M).group(1)
    stages.append(sum(float(x) for x in re.findall(r"dur=([\d.]+)", header)))
total, stages = total[5:], stages[5:]
print(f"S1 over one keep-alive connection, curl, {len(total)} requests: request {statistics.median(total):.2f} ms, "
      f"the worker's stages {statistics.median(stages):.2f} ms, hand-off {statistics.median([a - b for a, b in zip(total, stages)]):.2f} ms (median)")
print(f"  from curl's pretransfer (its own setup of the request left out) to the last byte, less the stages: "
      f"{statistics.median([t - p - s for t, p, s in zip(total, pre, stages)]):.2f} ms (median)")
print(f"  curl's timestamps (median): pretransfer {statistics.median(pre):.2f} ms, first byte less the stages "
      f"{statistics.median([f - s for f, s in zip(first, stages)]):.2f} ms, last byte less first {statistics.median([t - f for t, f in zip(total, first)]):.2f} ms")
PY
build/bench/round-trip | sed 's/^/  floor: /'
