#!/usr/bin/env bash
# srgb-floor.sh [ROUNDS]: how low sRGB output at 4 samples can go on llvmpipe, against the linear
# opaque frame at 4 samples (the issue's goal: ≤ 1.1×). Builds HEAD's output-kinds four times, each
# in a git worktree: as it is; with the encode in scene.frag made the identity (what the draw costs
# without it); with the resolve a blit of the encoded samples instead of resolve.frag (the cost of
# the linear frame's own resolve, which every resolve of 4 samples to one pixel at least pays);
# and both. Only the first gives right pixels: the others measure what a step costs. Then runs
# `output-kinds --kind 4` (linear) and `--kind 5` (sRGB), each a stream in a process of its own,
# alternated over ROUNDS (default 5) rounds; prints each round's sums and their ratio, then each
# variant's median ratio (the machine is shared: a round's pair of processes can differ by a burst).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
rounds=${1:-5}
work=$(mktemp -d)
variants=(exact identity-encode blit-resolve both)
cleanup() {
  for v in "${variants[@]}"; do git -C "$root" worktree remove --force "$work/$v" 2> /dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
for v in "${variants[@]}"; do
  git -C "$root" worktree add -q --detach "$work/$v" HEAD
  (
    cd "$work/$v"
    if [ "$v" = identity-encode ] || [ "$v" = both ]; then
      perl -0pi -e 's/vec3 srgbEncode\(vec3 c\) \{.*?\n\}/vec3 srgbEncode(vec3 c) {\n    return c;\n}/s' renderer/shaders/color.glsl
      grep -q 'return c;' renderer/shaders/color.glsl
    fi
    if [ "$v" = blit-resolve ] || [ "$v" = both ]; then
      perl -pi -e 's/if \(!drawn\.empty\(\) && f\.shaderResolve\) resolveSamples/if (false) resolveSamples/; s/if \(!drawn\.empty\(\) && !f\.shaderResolve\)/if (!drawn.empty())/' renderer/gl/Readback.cpp
      grep -q 'if (false) resolveSamples' renderer/gl/Readback.cpp
    fi
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$work/$v.log" 2>&1
    cmake --build build --target output-kinds >> "$work/$v.log" 2>&1
  ) || { cat "$work/$v.log"; exit 1; }
done
sum() { LP_NUM_THREADS=${LP_NUM_THREADS:-0} "$work/$1/build/bench/output-kinds" --runs 100 --kind "$2" | awk '$NF ~ /^[0-9.]+$/ && NF > 6 {print $(NF - 2)}'; }
echo "S1's sphere at 512², 4 samples: sums of draw + readback + encode (ms), medians of 100 frames, each a stream in its own process"
printf '  %-16s %6s %16s %16s %16s\n' variant round "linear (ms)" "srgb (ms)" "srgb × linear"
for r in $(seq "$rounds"); do
  for v in "${variants[@]}"; do
    linear=$(sum "$v" 4) srgb=$(sum "$v" 5)
    ratio=$(echo "$srgb / $linear" | bc -l)
    printf '  %-16s %6d %16s %16s %16.2f\n' "$v" "$r" "$linear" "$srgb" "$ratio"
    echo "$v $ratio" >> "$work/ratios"
  done
done
echo "median srgb × linear over the rounds (min-max):"
for v in "${variants[@]}"; do
  awk -v v="$v" '$1 == v {print $2}' "$work/ratios" | sort -g | awk -v v="$v" '{r[NR] = $1} END {printf "  %-16s %.2f (%.2f-%.2f)\n", v, r[int((NR + 1) / 2)], r[1], r[NR]}'
done
