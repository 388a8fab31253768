#!/usr/bin/env bash
# Builds both images with buildah (Debian's package; chroot isolation, vfs storage: what works
# in this project's sandbox), in Docker format so that the HEALTHCHECK is kept (OCI has none):
#   localhost/trompe:VERSION and :latest   the default (`full`: with Assimp)
#   localhost/trompe:VERSION-slim and :slim  without the codec module
# (VERSION: CMakeLists.txt's project(VERSION), the one place it is written; the manifests pin it.)
# The base is debian:12 where a registry is reachable, else localhost/debian:12 made by
# docker/debian12-base.sh (BASE=... picks another). Prints each image's size.
# Usage: docker/build-image.sh [TARGET ...]   (default: full slim; needs root)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
b=(buildah --storage-driver vfs)
command -v buildah >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends buildah; }
base="${BASE:-}"
if [ -z "$base" ]; then
  if "${b[@]}" inspect --type image localhost/debian:12 >/dev/null 2>&1; then base=localhost/debian:12
  elif "${b[@]}" pull --quiet docker.io/library/debian:12 >/dev/null 2>&1; then base=docker.io/library/debian:12
  else bash "$repo/docker/debian12-base.sh" >/dev/null && base=localhost/debian:12; fi
fi
commit="$(git -C "$repo" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
version="$(sed -n 's/^project(trompe VERSION \([0-9.]*\).*/\1/p' "$repo/CMakeLists.txt")"
targets=("$@"); [ ${#targets[@]} -gt 0 ] || targets=(full slim)
for target in "${targets[@]}"; do
  tag=latest pinned="$version"; [ "$target" = full ] || tag="$target" pinned="$version-$target"
  echo "building localhost/trompe:$pinned and :$tag (target $target, base $base, commit $commit)"
  "${b[@]}" bud --quiet --isolation chroot --layers --format docker --build-arg BASE="$base" --build-arg TROMPE_COMMIT="$commit" --build-arg TROMPE_VERSION="$version" \
    -f "$repo/docker/Dockerfile" --target "$target" -t "localhost/trompe:$pinned" -t "localhost/trompe:$tag" "$repo" >/dev/null
  "${b[@]}" images --format '{{.Name}}:{{.Tag}} {{.Size}}' "localhost/trompe:$tag"
done
