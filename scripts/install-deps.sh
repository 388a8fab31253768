#!/usr/bin/env bash
# Installs what Trompe needs on Debian 12, as root; installs nothing that is already there.
#   scripts/install-deps.sh          everything: building, testing, fuzzing, the scale-out test
#   scripts/install-deps.sh build    only what building the product needs (the container image's
#                                    build stage: no test, fuzz or browser tools)
set -euo pipefail
build=(
  build-essential cmake ninja-build ccache pkg-config git
  libboost-dev libboost-system-dev nlohmann-json3-dev libglm-dev libassimp-dev zlib1g-dev libdeflate-dev libisal-dev libspng-dev libjpeg62-turbo-dev libcli11-dev
  libegl-dev libegl-mesa0 libgl1-mesa-dri libopengl-dev libgl-dev
)
tests=(
  libgtest-dev googletest libopenimageio-dev # OpenImageIO writes the tests' images
  python3 python3-jsonschema curl nodejs
  clang libclang-rt-14-dev clang-format clang-tidy # fuzzing; scripts/check.sh
  haproxy prometheus # the scale-out test (deploy/scale-out/) and `promtool check metrics`
  chromium           # the page test (tests/page/, driven by playwright-core from npm)
)
packages=("${build[@]}")
[ "${1:-all}" = build ] || packages+=("${tests[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm, for the Kubernetes manifests' validator: Debian's package, unless an npm is already there
# (a nodesource nodejs bundles its own and conflicts with Debian's npm).
if [ "${1:-all}" != build ]; then
  command -v npm >/dev/null || dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed" || missing+=(npm)
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
