#!/usr/bin/env bash
# Does a change leave the CPU reference's images as they were? Renders every example and a set of
# the differential generator's random scenes with two builds of reference-render, with and without
# --analytic, and compares the PNGs byte for byte (cmp): the evidence a refactoring of reference/
# owes. A scene both builds refuse alike (mesh files: reference-render does not import them) counts
# apart; one build failing alone is a difference.
#   bench/same-reference.sh OLD_REFERENCE_RENDER [NEW (default build/bench/reference-render)]
# Environment: SCENES (random scenes, default 200), DIFFERENTIAL (the generator, default
# build/bench/differential; absent: examples only).
set -euo pipefail
cd "$(dirname "$0")/.."
old="$1"
new="${2:-build/bench/reference-render}"
generator="${DIFFERENTIAL:-build/bench/differential}"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/scenes" "$dir/old" "$dir/new"
cp examples/*.json "$dir/scenes/"
[ ! -x "$generator" ] || "$generator" --dump "$dir/scenes" --scenes "${SCENES:-200}" --size 48
same=0 differ=0 refused=0
for scene in "$dir"/scenes/*.json; do
  for flag in "" --analytic; do
    name="$(basename "$scene" .json)$flag.png"
    okOld=0 okNew=0
    # In a subshell of its own, so that an abort is a status here, not the shell's message.
    ("$old" "$scene" "$dir/old/$name" $flag; exit $?) > /dev/null 2>&1 || okOld=$?
    ("$new" "$scene" "$dir/new/$name" $flag; exit $?) > /dev/null 2>&1 || okNew=$?
    if [ "$okOld" != 0 ] || [ "$okNew" != 0 ]; then
      if [ "$okOld" != 0 ] && [ "$okNew" != 0 ]; then refused=$((refused + 1)); echo "refused by both: $name"; else differ=$((differ + 1)); echo "fails in one build only: $name"; fi
    elif cmp -s "$dir/old/$name" "$dir/new/$name"; then same=$((same + 1)); else differ=$((differ + 1)); echo "differs: $name"; fi
  done
done
echo "same-reference: $same byte-identical, $differ differ, $refused refused by both ($old against $new)"
[ "$differ" = 0 ]
