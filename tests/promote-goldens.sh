#!/usr/bin/env bash
# Promotes reviewed actual images to goldens: tests/goldens/NAME.actual.png → NAME.png.
# Look at each .actual.png (and .diff.png) before running this.
set -euo pipefail
cd "$(dirname "$0")/goldens"
shopt -s nullglob
for actual in *.actual.png; do
  name=${actual%.actual.png}
  mv "$actual" "$name.png"
  rm -f "$name.diff.png"
  echo "promoted $name"
done
