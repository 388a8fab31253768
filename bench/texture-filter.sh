#!/usr/bin/env bash
# texture-filter.sh [NEW_TROMPE] [OLD_TROMPE] [RUNS]: the cost of exact linear filtering. Renders a
# 512² plane textured with a 1024² noise PNG (linear filter, magnified and minified: a tilted
# view) RUNS times in one `trompe render` batch per binary, both binaries in the same run, and
# prints the median upload+draw+readback per binary and their ratio. Default OLD: build-dev/trompe.
set -euo pipefail
cd "$(dirname "$0")/.."
new="${1:-build/trompe}" old="${2:-build-dev/trompe}" runs="${3:-30}"
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
/usr/bin/python3 - "$dir" "$runs" <<'PY'
import base64, json, os, random, struct, sys, zlib
d, runs = sys.argv[1], int(sys.argv[2])
random.seed(7); w = h = 1024
raw = b"".join(b"\0" + bytes(random.randrange(256) for _ in range(4 * w)) for _ in range(h))
chunk = lambda t, b: struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw, 1)) + chunk(b"IEND", b"")
uri = "data:image/png;base64," + base64.b64encode(png).decode()
for filt in ("nearest", "linear"):
    scene = {"version": 1, "camera": {"eye": [0, 0.6, 1.6], "target": [0, 0, 0]},
             "textures": {"t": {"source": {"image": uri}, "filter": filt}},
             "materials": {"m": {"texture": "t"}}, "meshes": {"p": {"primitive": "plane", "size": 3}},
             "objects": [{"mesh": "p", "material": "m"}]}
    os.makedirs(f"{d}/{filt}", exist_ok=True)
    for i in range(runs):
        json.dump(scene, open(f"{d}/{filt}/s{i:03d}.json", "w"))
PY
median() { sort -n | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for filt in nearest linear; do
  for bin in "$old" "$new"; do
    "$bin" render "$dir/$filt"/*.json -o "$dir/out" --timings 2> "$dir/t.txt" >/dev/null
    m=$(awk '/upload/ {s = 0; for (i = 1; i < NF; i++) if ($i == "upload" || $i == "draw" || $i == "readback") s += $(i + 1); print s}' "$dir/t.txt" | tail -n +2 | median)
    echo "$filt $bin upload+draw+readback median ${m} ms"
    eval "t_${filt}_$([ "$bin" = "$new" ] && echo new || echo old)=$m"
  done
done
echo "linear new/old: $(awk -v a="$t_linear_new" -v b="$t_linear_old" 'BEGIN{printf "%.2f", a/b}')  nearest new/old: $(awk -v a="$t_nearest_new" -v b="$t_nearest_old" 'BEGIN{printf "%.2f", a/b}')"
