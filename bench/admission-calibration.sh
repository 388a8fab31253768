#!/usr/bin/env bash
# Measures what server/Admission.h's cost model estimates: peak RSS (/usr/bin/time -f %M) of
# `trompe render` on scenes that each stress one contributor, less an empty scene's baseline,
# per unit (triangle, texel, pixel, JSON value). bench/admission-calibration.sh [build/trompe]
set -euo pipefail
cd "$(dirname "$0")/.."
trompe="${1:-build/trompe}"
[ -x /usr/bin/time ] || apt-get install -y -qq time > /dev/null
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
scene() { # name width height samples shading mesh textures material
  echo "{\"version\":1,\"output\":{\"width\":$2,\"height\":$3,\"samples\":$4},\"shading\":\"$5\",\"meshes\":{\"m\":$6},\"textures\":$7,\"materials\":{\"t\":$8},\"objects\":[{\"mesh\":\"m\",\"material\":\"t\"}]}" > "$dir/$1.json"
}
scene base 64 64 1 phong '{"primitive":"sphere","slices":8,"stacks":4}' '{}' '{}'
scene tri4m 64 64 1 phong '{"primitive":"sphere","slices":2048,"stacks":1024}' '{}' '{}'
scene tex-linear 64 64 1 phong '{"primitive":"plane"}' '{"c":{"source":{"checker":{"size":[4096,4096]}},"filter":"linear"}}' '{"texture":"c"}'
scene tex-trilinear 64 64 1 phong '{"primitive":"plane"}' '{"c":{"source":{"checker":{"size":[4096,4096]}}}}' '{"texture":"c"}'
scene frame-1 8192 2048 1 phong '{"primitive":"sphere","slices":8,"stacks":4}' '{}' '{}'
scene frame-4 8192 2048 4 phong '{"primitive":"sphere","slices":8,"stacks":4}' '{}' '{}'
scene frame-4-toon 4096 4096 4 toon '{"primitive":"sphere","slices":8,"stacks":4}' '{}' '{}'
/usr/bin/python3 -c "import json; print(json.dumps({'version':1,'meshes':{},'objects':[],'extras':[0]*3000000}))" > "$dir/values-3m.json"
peak() { /usr/bin/time -f %M "$trompe" render "$dir/$1.json" -o "$dir/$1.png" 2>&1 >/dev/null | tail -n 1; }
base=$(peak base)
echo "baseline (empty scene): $((base / 1024)) MiB"
per() { # name units label
  local kb; kb=$(peak "$1")
  /usr/bin/python3 -c "print(f'%-14s %8.1f MiB over baseline, %6.1f B per %s' % ('$1', ($kb - $base) / 1024, ($kb - $base) * 1024 / $2, '$3'))"
}
per tri4m $((2 * 2048 * 1024 - 2 * 2048)) triangle
per tex-linear $((4096 * 4096)) texel
per tex-trilinear $((4096 * 4096)) texel
per frame-1 $((8192 * 2048)) pixel
per frame-4 $((8192 * 2048)) pixel
per frame-4-toon $((4096 * 4096)) pixel
per values-3m 3000005 "JSON value"
