#!/usr/bin/env bash
# Makes the base image `localhost/debian:12` for buildah where no container registry can be reached
# (this project's machines reach Debian's mirrors but not Docker Hub): debootstrap bookworm,
# minbase (the variant the official debian:12 image is built from), its apt lists and caches
# removed, imported FROM scratch. Where Docker Hub is reachable, `debian:12` itself is the base.
# Usage: docker/debian12-base.sh [WORKDIR]   (default /var/tmp/trompe-image; needs root)
set -euo pipefail
work="${1:-/var/tmp/trompe-image}"
mirror="${DEBIAN_MIRROR:-http://deb.debian.org/debian}"
storage=(--storage-driver vfs)
for tool in debootstrap buildah; do
  command -v "$tool" >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$tool"; }
done
mkdir -p "$work"
if [ ! -e "$work/rootfs/.debootstrap-done" ]; then
  rm -rf "$work/rootfs"
  echo "debootstrap bookworm (minbase) into $work/rootfs"
  debootstrap --variant=minbase bookworm "$work/rootfs" "$mirror" >"$work/debootstrap.log"
  touch "$work/rootfs/.debootstrap-done"
fi
chroot "$work/rootfs" apt-get clean
rm -rf "$work/rootfs/var/lib/apt/lists/"* "$work/rootfs/var/cache/apt/"*.bin
echo "deb $mirror bookworm main
deb $mirror bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main" >"$work/rootfs/etc/apt/sources.list"
tar --exclude=./.debootstrap-done -C "$work/rootfs" -cf "$work/rootfs.tar" .
printf 'FROM scratch\nADD rootfs.tar /\nCMD ["bash"]\n' >"$work/Containerfile"
buildah "${storage[@]}" bud --isolation chroot -f "$work/Containerfile" -t localhost/debian:12 "$work" >/dev/null
buildah "${storage[@]}" images --format '{{.Name}}:{{.Tag}} {{.Size}}' localhost/debian:12
