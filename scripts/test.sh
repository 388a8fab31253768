#!/usr/bin/env bash
# One command: install, build (warnings as errors, assertions on), check the style (scripts/check.sh:
# clang-format, clang-tidy), and run every test (unit, GL on llvmpipe, schema, integration,
# hostile traffic, the clients), the unit and server tiers under ASan + UBSan
# (scripts/sanitize-short.sh), then a short fuzz of every harness (bench/fuzz.sh; FUZZ_SECONDS
# each, default 8; 0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
TROMPE_WERROR=1 TROMPE_ASSERTS=1 bash scripts/build.sh
bash scripts/check.sh build
(cd build && ctest --output-on-failure -j "$(nproc)" --timeout 600)
# The unit and server tiers again under ASan + UBSan (clang), in build-fuzz/, which the fuzz step
# reuses; SANITIZE=0 skips it.
[ "${SANITIZE:-1}" = 0 ] || bash scripts/sanitize-short.sh
fuzz_seconds="${FUZZ_SECONDS:-8}"
if [ "$fuzz_seconds" != 0 ]; then
  echo "fuzzing each harness for ${fuzz_seconds} s (bench/fuzz.sh)"
  bash bench/fuzz.sh "$fuzz_seconds"
fi
