#!/usr/bin/env bash
# The style tools, run by the README's test command (scripts/test.sh) after the build:
#   clang-format  every C++ file git tracks must be formatted as .clang-format says;
#   clang-tidy    the product's sources (protocol, assets, renderer, server, app) with .clang-tidy,
#                 warnings as errors, on the build's compile_commands.json;
#   duplicates    where the tool is installed: what the uncommitted change repeats (a report,
#                 never a failure).
# Usage: scripts/check.sh [BUILD_DIR]  (default build). CHECK_TIDY=0 skips clang-tidy;
# `scripts/check.sh --fix` rewrites the files clang-format would change instead of failing.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
if [ "${1:-}" = --fix ]; then fix=1; shift; fi
build="${1:-build}"
mapfile -t sources < <(git ls-files '*.cpp' '*.h')
if [ "$fix" = 1 ]; then
  clang-format -i "${sources[@]}"
  exit 0
fi
status=0
echo "check: clang-format on ${#sources[@]} files"
if ! clang-format --dry-run --Werror "${sources[@]}" 2> "$build/clang-format.log"; then
  grep -E "^[^ ].*: (error|warning):" "$build/clang-format.log" | head -20
  echo "check: clang-format: $(grep -cE ': (error|warning):' "$build/clang-format.log") places differ (scripts/check.sh --fix rewrites them)"
  status=1
fi
if [ "${CHECK_TIDY:-1}" != 0 ]; then
  [ -f "$build/compile_commands.json" ] || { echo "check: no $build/compile_commands.json (build first)"; exit 1; }
  mapfile -t product < <(git ls-files 'protocol/*.cpp' 'assets/*.cpp' 'renderer/*.cpp' 'reference/*.cpp' 'server/*.cpp' 'app/*.cpp')
  echo "check: clang-tidy on ${#product[@]} files ($(nproc) at a time)"
  start=$(date +%s)
  if ! printf '%s\n' "${product[@]}" | xargs -P "$(nproc)" -n 1 clang-tidy -p "$build" --quiet > "$build/clang-tidy.log" 2>&1; then
    grep -E ": (error|warning):" "$build/clang-tidy.log" | sort -u | head -30
    echo "check: clang-tidy found problems ($build/clang-tidy.log)"
    status=1
  fi
  echo "check: clang-tidy took $(( $(date +%s) - start )) s"
fi
if command -v duplicates > /dev/null; then
  echo "check: duplicates --change (a report)"
  duplicates --change || true
fi
[ "$status" = 0 ] && echo "check: clean"
exit "$status"
