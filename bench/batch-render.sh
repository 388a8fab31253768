#!/usr/bin/env bash
# bench/batch-render.sh [RUNS]: every example rendered by one `trompe render` (one GL context)
# against one process per scene (EGL initialised, shaders compiled, each time). Wall seconds.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(ls examples/*.json | wc -l) scenes"
for _ in $(seq "$runs"); do
  a=$(date +%s.%N); build/trompe render examples/*.json -o "$out/batch"; b=$(date +%s.%N)
  for f in examples/*.json; do build/trompe render "$f" -o "$out/one.png"; done; c=$(date +%s.%N)
  awk -v a="$a" -v b="$b" -v c="$c" 'BEGIN { printf "one process %.2f s   one per scene %.2f s\n", b - a, c - b }'
done
