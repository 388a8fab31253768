#!/usr/bin/env bash
# Fuzzes every harness in fuzz/ with libFuzzer (ASan + UBSan) for SECONDS each:
#   bench/fuzz.sh [SECONDS] [HARNESS...]      (default 300 s each, all five harnesses)
# Builds build-fuzz/ with clang; seeds from the examples and goldens (fuzz/seeds.py) plus the
# kept regressions; the corpus grows in build-fuzz/corpus/. A crash is copied into
# fuzz/regressions/<harness>/ (commit it: FuzzRegressionTest replays it) and the script fails.
# The README's test command runs it for a few seconds per harness.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-300}"
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_http fuzz_scene_parser fuzz_compare_request fuzz_mesh_import fuzz_image_decode)
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTROMPE_FUZZ=ON > build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
cmake --build build-fuzz --target fuzzers 2>&1 | tail -n 1
# The harnesses link the server library, which loads no GL (tests/link/no_gl.sh; build/trompe does).
if [ -x build/trompe ]; then
  bash tests/link/no_gl.sh --gl build/trompe "${harnesses[@]/#/build-fuzz/fuzz/}" > build-fuzz/no-gl.log || { cat build-fuzz/no-gl.log; exit 1; }
fi
corpus=build-fuzz/corpus
rm -rf "$corpus/seeds"
/usr/bin/python3 fuzz/seeds.py "$corpus/seeds"
failed=0
passed=0
printf '%-22s %10s %8s %8s %s\n' harness executions exec/s corpus crashes
for h in "${harnesses[@]}"; do
  mkdir -p "$corpus/$h" "build-fuzz/crashes/$h" "fuzz/regressions/$h"
  rm -f "build-fuzz/crashes/$h"/*
  # Leaks are not failures here: OpenImageIO and Assimp keep process-wide caches.
  if ! ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      "build-fuzz/fuzz/$h" -max_total_time="$seconds" -max_len=200000 -rss_limit_mb=2560 -timeout=20 \
      -artifact_prefix="build-fuzz/crashes/$h/" -print_final_stats=1 \
      "$corpus/$h" "$corpus/seeds/$h" "fuzz/regressions/$h" > "build-fuzz/$h.log" 2>&1; then
    failed=1
  fi
  execs=$(grep -m1 'stat::number_of_executed_units' "build-fuzz/$h.log" | awk '{print $2}')
  rate=$(grep -m1 'stat::average_exec_per_sec' "build-fuzz/$h.log" | awk '{print $2}')
  crashes=$(find "build-fuzz/crashes/$h" -type f | wc -l)
  printf '%-22s %10s %8s %8s %s\n' "$h" "${execs:-?}" "${rate:-?}" "$(ls "$corpus/$h" | wc -l)" "$crashes"
  if [ "$crashes" -eq 0 ] && grep -q 'stat::number_of_executed_units' "build-fuzz/$h.log"; then passed=$((passed + 1)); fi
  if [ "$crashes" -gt 0 ]; then
    cp "build-fuzz/crashes/$h"/* "fuzz/regressions/$h/"
    grep -m3 -E 'ERROR|SUMMARY|terminate' "build-fuzz/$h.log" || true
    echo "  kept in fuzz/regressions/$h/ (log: build-fuzz/$h.log)"
  fi
done
echo "fuzz: $passed passed, $((${#harnesses[@]} - passed)) failed"
exit "$failed"
