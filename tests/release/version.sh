#!/usr/bin/env bash
# VersionInOnePlaceTest: the version is CMakeLists.txt's project(VERSION) alone; everything that
# names it follows: the binary's --version, CHANGELOG.md's newest release, the images' tags
# (docker/build-image.sh reads it from CMakeLists.txt) and every manifest's pin.
# Usage: version.sh SOURCE_DIR VERSION TROMPE
set -euo pipefail
src="$1" version="$2" trompe="$3"
fail() { echo "VersionInOnePlaceTest: $*"; exit 1; }
"$trompe" --version | grep -q "^trompe $version\b" || fail "trompe --version says '$("$trompe" --version | head -1)', not $version"
newest=$(grep -m1 -oE '^## \[[0-9]+\.[0-9]+\.[0-9]+\]' "$src/CHANGELOG.md" | tr -d '#[] ')
[ "$newest" = "$version" ] || fail "CHANGELOG.md's newest release is '$newest', not $version"
grep -q 'sed -n .s/^project(trompe VERSION' "$src/docker/build-image.sh" || fail "docker/build-image.sh does not read the version from CMakeLists.txt"
! grep -n 'image.version="[0-9]' "$src/docker/Dockerfile" || fail "docker/Dockerfile writes a version of its own (take TROMPE_VERSION)"
pins=$(grep -rhoE 'image: *(localhost/)?trompe:[^ ]+' "$src/docker" "$src/deploy" --include='*.yaml' | sed 's/.*trompe://' | sort -u)
[ -n "$pins" ] || fail "no manifest pins an image"
for pin in $pins; do
  [ "$pin" = "$version" ] || [ "$pin" = "$version-slim" ] || fail "a manifest pins trompe:$pin, not $version"
done
echo "VersionInOnePlaceTest: $version everywhere (the binary, CHANGELOG.md, the images, every manifest)"
