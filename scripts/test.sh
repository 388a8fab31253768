#!/usr/bin/env bash
# One command: install, build, and run every test (unit, GL on llvmpipe, schema, integration,
# hostile traffic, the clients), then a short fuzz of every harness (bench/fuzz.sh; FUZZ_SECONDS
# each, default 8; 0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)" --timeout 600)
fuzz_seconds="${FUZZ_SECONDS:-8}"
if [ "$fuzz_seconds" != 0 ]; then
  echo "fuzzing each harness for ${fuzz_seconds} s (bench/fuzz.sh)"
  bash bench/fuzz.sh "$fuzz_seconds"
fi
