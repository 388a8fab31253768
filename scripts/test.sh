#!/usr/bin/env bash
# One command: install, build, and run every test (unit, GL on llvmpipe, schema, integration).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 600
