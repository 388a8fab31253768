#!/usr/bin/env bash
# bench/http-latency.sh [N]: end-to-end latency of POST /v1/render for each example, through a
# fresh `build/trompe serve` on a free loopback port (curl's time_total; median and worst of N).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-20}
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
build/trompe serve --port "$port" 2>/tmp/trompe-bench.log &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null || true' EXIT
for _ in $(seq 100); do curl -sf "localhost:$port/readyz" >/dev/null && break; sleep 0.1; done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
grep -m1 'listening' /tmp/trompe-bench.log; grep -m1 'GL_RENDERER' /tmp/trompe-bench.log
printf "%-18s %10s %10s %8s\n" example median_ms worst_ms bytes
for f in examples/*.json; do
  times=()
  for _ in $(seq "$n"); do
    times+=("$(curl -s -o /tmp/trompe-bench.png -w '%{time_total}' -H 'Content-Type: application/json' --data-binary @"$f" "localhost:$port/v1/render")")
  done
  sorted=$(printf '%s\n' "${times[@]}" | sort -n)
  median=$(echo "$sorted" | sed -n "$(( (n + 1) / 2 ))p")
  worst=$(echo "$sorted" | tail -1)
  awk -v name="$(basename "$f" .json)" -v m="$median" -v w="$worst" -v b="$(stat -c %s /tmp/trompe-bench.png)" \
    'BEGIN { printf "%-18s %10.1f %10.1f %8d\n", name, m * 1000, w * 1000, b }' 
done
