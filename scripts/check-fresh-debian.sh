#!/usr/bin/env bash
# Proves the README's two commands on a truly fresh Debian 12, as root: debootstraps bookworm
# (minbase, as the debian:12 image) into a folder, copies a clean clone of HEAD into it and, in a
# chroot, runs the test command (scripts/test.sh), then the serve command (scripts/serve.sh) and
# asks the service for /readyz and a render. Nothing of the host's -dev packages is visible inside.
# Usage: scripts/check-fresh-debian.sh [ROOT]   (default /var/tmp/trompe-fresh-debian; reused
# only if it holds a finished debootstrap, the clone is always fresh). Takes 20-40 min on 2 cores.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
root="${1:-/var/tmp/trompe-fresh-debian}"
mirror="${DEBIAN_MIRROR:-http://deb.debian.org/debian}"
command -v debootstrap >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap; }
if [ ! -e "$root/.debootstrap-done" ]; then
  rm -rf "$root"
  echo "debootstrap bookworm (minbase) into $root"
  debootstrap --variant=minbase bookworm "$root" "$mirror" >/dev/null
  touch "$root/.debootstrap-done"
fi
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
# The network as the host sees it: where the host trusts extra CAs (a TLS-inspecting proxy, as in
# this project's sandbox), npm in the chroot gets them through NODE_EXTRA_CA_CERTS. That is the
# host's network, not a package: it hides no install step.
extra_ca=()
if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
  cat /usr/local/share/ca-certificates/*.crt > "$root/etc/trompe-host-extra-ca.crt"
  extra_ca=(NODE_EXTRA_CA_CERTS=/etc/trompe-host-extra-ca.crt)
fi
mounted=()
cleanup() { for ((k=${#mounted[@]}-1; k>=0; k--)); do umount -l "${mounted[k]}" 2>/dev/null || true; done; }
trap cleanup EXIT
for m in proc sys dev; do mount --bind "/$m" "$root/$m"; mounted+=("$root/$m"); done
rm -rf "$root/src/trompe"; mkdir -p "$root/src"
git clone -q "$repo" "$root/src/trompe"
echo "in the chroot: bash scripts/test.sh"
chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root FUZZ_SECONDS="${FUZZ_SECONDS:-2}" "${extra_ca[@]}" \
  bash -c 'cd /src/trompe && bash scripts/test.sh' 
echo "in the chroot: bash scripts/serve.sh, then /readyz and a render"
chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root bash -c '
  cd /src/trompe
  bash scripts/serve.sh --port 18080 >/tmp/serve.log 2>&1 &
  for i in $(seq 1 600); do curl -fs http://127.0.0.1:18080/readyz >/dev/null 2>&1 && break; sleep 0.5; done
  curl -fs http://127.0.0.1:18080/readyz
  code=$(curl -s -o /tmp/s1.png -w "%{http_code}" -H "Content-Type: application/json" --data-binary @examples/phong-sphere.json http://127.0.0.1:18080/v1/render)
  kill %1; wait || true
  test "$code" = 200 && head -c 8 /tmp/s1.png | od -An -c | grep -q "P   N   G" && echo "fresh Debian 12: test and serve commands OK (render 200, PNG)"
  test "$code" = 200'
