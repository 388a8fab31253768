#!/usr/bin/env bash
# bench/big-scene.sh [OBJECTS]: a scene of OBJECTS (default 100000, the limit) small cubes, as one
# 9 MB body: wall seconds of `trompe validate` (process start, JSON parse, validation) and the
# stage timings of `trompe render`; then the same with a distinct mesh per object (a meshes map of
# OBJECTS keys).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-100000}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 - "$n" "$dir/scene.json" <<'PY'
import json, sys
n, path = int(sys.argv[1]), sys.argv[2]
side = int(n ** 0.5) + 1
objects = [{"mesh": "c", "transform": {"translate": [(i % side) * 0.1 - side * 0.05, (i // side) * 0.1 - side * 0.05, 0], "scale": 0.04}}
           for i in range(n)]
json.dump({"version": 1, "camera": {"eye": [0, 0, side * 0.13]}, "meshes": {"c": {"primitive": "cube"}}, "objects": objects}, open(path, "w"))
for i, o in enumerate(objects):
    o["mesh"] = f"c{i}"
json.dump({"version": 1, "camera": {"eye": [0, 0, side * 0.13]}, "meshes": {f"c{i}": {"primitive": "cube"} for i in range(n)}, "objects": objects},
          open(path.replace("scene.json", "meshes.json"), "w"))
PY
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $n objects, $(stat -c %s "$dir/scene.json") bytes"
for _ in 1 2 3; do /usr/bin/time -f "validate: %e s" build/trompe validate "$dir/scene.json" > /dev/null; done
build/trompe render "$dir/scene.json" -o "$dir/out.png" --timings
echo "one mesh per object: $(stat -c %s "$dir/meshes.json") bytes"
/usr/bin/time -f "validate: %e s" build/trompe validate "$dir/meshes.json" > /dev/null
build/trompe render "$dir/meshes.json" -o "$dir/out.png" --timings
