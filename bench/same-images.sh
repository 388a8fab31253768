#!/usr/bin/env bash
# Does a change leave every image as it was? Renders every example with two builds of trompe and
# compares the PNGs byte for byte (cmp): the evidence a refactoring owes.
#   bench/same-images.sh OLD_TROMPE [NEW_TROMPE (default build/trompe)]
# e.g. git worktree add /tmp/before HEAD~5 && (cd /tmp/before && bash scripts/build.sh) &&
#      bench/same-images.sh /tmp/before/build/trompe
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1"
new="${2:-build/trompe}"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/old" "$dir/new"
"$old" render examples/*.json -o "$dir/old/" > "$dir/log" 2>&1 || { cat "$dir/log"; exit 1; }
"$new" render examples/*.json -o "$dir/new/" > "$dir/log" 2>&1 || { cat "$dir/log"; exit 1; }
same=0 differ=0
for f in "$dir"/old/*.png; do
  name=$(basename "$f")
  if cmp -s "$f" "$dir/new/$name"; then same=$((same + 1)); else differ=$((differ + 1)); echo "differs: $name"; fi
done
echo "same-images: $same byte-identical, $differ differ ($("$old" --version | head -1) against $("$new" --version | head -1))"
[ "$differ" = 0 ]
