#!/usr/bin/env bash
# Installs what is missing (Debian 12, as root) and builds; leaves the executable at build/trompe.
# Environment: BUILD_TYPE (default RelWithDebInfo); TROMPE_PRODUCT_ONLY=1 builds the product alone
# (build/trompe and build/libtrompe-codecs.so, no tests or benchmarks; the container image);
# TROMPE_COMMIT names the commit where the sources have no .git; TROMPE_WERROR=1 makes warnings
# errors and TROMPE_ASSERTS=1 keeps assert() (the test command sets both).
set -euo pipefail
cd "$(dirname "$0")/.."
options=()
if [ "${TROMPE_PRODUCT_ONLY:-0}" = 1 ]; then
  bash scripts/install-deps.sh build
  options+=(-DTROMPE_TESTS=OFF)
else
  bash scripts/install-deps.sh
fi
[ -z "${TROMPE_COMMIT:-}" ] || options+=(-DTROMPE_COMMIT="$TROMPE_COMMIT")
[ "${TROMPE_WERROR:-0}" != 1 ] || options+=(-DTROMPE_WERROR=ON)
[ "${TROMPE_ASSERTS:-0}" != 1 ] || options+=(-DTROMPE_ASSERTS=ON)
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" "${options[@]}" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build 2>&1 | tail -n 3
