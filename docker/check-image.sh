#!/usr/bin/env bash
# Runs the container image for real with buildah (chroot isolation: this project's sandbox refuses
# `podman run`) and checks both of its paths against the host's build/trompe:
#   1. the service: `trompe serve` (the image's default command) answers /healthz through the
#      image's own HEALTHCHECK command, then renders examples/phong-sphere.json: the PNG must be
#      byte-identical to the host build's;
#   2. a batch: `trompe render` of every example into a mounted folder, as a non-root calling user
#      (CHECK_USER, default 1000:1000): the files must be that user's and identical to the host's.
# Usage: docker/check-image.sh [IMAGE]   (default localhost/trompe:latest; needs root and buildah)
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
image="${1:-localhost/trompe:latest}"
user="${CHECK_USER:-1000:1000}"
port="${CHECK_PORT:-18480}"
b=(buildah --storage-driver vfs)
work="$(mktemp -d)"
ctr="$("${b[@]}" from --quiet "$image")"
serving=""
cleanup() {
  [ -z "$serving" ] || kill "$serving" 2>/dev/null || true
  wait 2>/dev/null || true
  "${b[@]}" rm "$ctr" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
echo "image: $image ($("${b[@]}" images --format '{{.Size}}' "$image"))"
echo "  user $("${b[@]}" inspect --format '{{.OCIv1.Config.User}}' "$image"), entrypoint $("${b[@]}" inspect --format '{{.OCIv1.Config.Entrypoint}}' "$image"), cmd $("${b[@]}" inspect --format '{{.OCIv1.Config.Cmd}}' "$image")"
health="$("${b[@]}" inspect "$image" | /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["Docker"]["config"]["Healthcheck"]["Test"][-1])')" \
  || { echo "FAIL: the image has no HEALTHCHECK (built in OCI format? use --format docker)"; exit 1; }
echo "  healthcheck: $health"

# 1. The service. chroot isolation shares the host's network, so the host reaches it on loopback.
"${b[@]}" run --isolation chroot "$ctr" -- trompe serve --host 127.0.0.1 --port "$port" >"$work/serve.log" 2>&1 &
serving=$!
for _ in $(seq 1 300); do curl -fs "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && break; sleep 0.1; done
curl -fs "http://127.0.0.1:$port/readyz" >/dev/null || { cat "$work/serve.log"; echo "FAIL: the service did not become ready"; exit 1; }
head -n 2 "$work/serve.log" | sed 's/^/  serve: /'
# The image's HEALTHCHECK command, run inside the container (the port is the image's 8080: ask ours).
check="${health//8080/$port}"
"${b[@]}" run --isolation chroot "$ctr" -- bash -c "$check" && echo "  HEALTHCHECK command: healthy" || { echo "FAIL: the HEALTHCHECK command"; exit 1; }
code=$(curl -s -o "$work/service.png" -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$repo/examples/phong-sphere.json" "http://127.0.0.1:$port/v1/render")
"$repo/build/trompe" render "$repo/examples/phong-sphere.json" -o "$work/host.png" >/dev/null
[ "$code" = 200 ] && cmp -s "$work/service.png" "$work/host.png" || { echo "FAIL: the service's render ($code) differs from the host build's"; exit 1; }
echo "  service: POST /v1/render phong-sphere.json → 200, $(stat -c %s "$work/service.png") bytes, identical to the host build's"
kill -INT "$serving"; wait "$serving" 2>/dev/null || true; serving=""
# ... and it reports a stopped service as unhealthy.
for _ in $(seq 1 50); do curl -fs "http://127.0.0.1:$port/healthz" >/dev/null 2>&1 || break; sleep 0.1; done
! "${b[@]}" run --isolation chroot "$ctr" -- bash -c "$check" 2>/dev/null || { echo "FAIL: the HEALTHCHECK command passed with no service"; exit 1; }
echo "  HEALTHCHECK command with the service stopped: unhealthy"

# 2. A batch into a mounted folder, as the calling user.
mkdir -p "$work/out"; chown "$user" "$work/out"
# The slim image has no codec module: the examples with mesh files or image textures must fail,
# each with the 422 that says so, and the others render as in the full image.
slim=0
"${b[@]}" run --isolation chroot "$ctr" -- test -e /usr/local/lib/trompe/libtrompe-codecs.so >/dev/null 2>&1 || slim=1
"${b[@]}" run --isolation chroot --user "$user" -v "$work/out:/out" "$ctr" -- \
  sh -c 'exec trompe render /usr/share/trompe/examples/*.json -o /out/' >"$work/batch.log" 2>&1 || [ $slim = 1 ] || { cat "$work/batch.log"; echo "FAIL: the batch"; exit 1; }
"$repo/build/trompe" render "$repo"/examples/*.json -o "$work/host/" >/dev/null
n=0 refused=0
for f in "$work/host"/*.png; do
  name="$(basename "$f")"
  if [ $slim = 1 ] && [ ! -e "$work/out/$name" ]; then
    grep -q "examples/${name%.png}.json: .*codec module libtrompe-codecs.so .* could not be opened" "$work/batch.log" \
      || { cat "$work/batch.log"; echo "FAIL: $name is missing without the codec module's 422"; exit 1; }
    refused=$((refused + 1)); continue
  fi
  cmp -s "$f" "$work/out/$name" || { echo "FAIL: $name differs from the host build's (or is missing)"; exit 1; }
  owner="$(stat -c %u:%g "$work/out/$name")"
  [ "$owner" = "$user" ] || { echo "FAIL: $name is owned by $owner, not $user"; exit 1; }
  n=$((n + 1))
done
[ "$n" -gt 0 ] && [ "$(ls "$work/out" | wc -l)" = "$n" ] || { echo "FAIL: $n files from the host, $(ls "$work/out" | wc -l) from the image"; exit 1; }
echo "  batch: $n examples rendered into a mounted folder as $user, owned by $user, identical to the host build's"
[ $slim = 0 ] || echo "  batch: $refused examples (mesh files, image textures) refused with the missing codec module's 422, as the slim image should"
echo "image check passed: $image"
