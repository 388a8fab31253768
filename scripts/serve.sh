#!/usr/bin/env bash
# One command: install, build, and serve on 127.0.0.1:8080 (flags are passed to `trompe serve`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec build/trompe serve --host 127.0.0.1 --port 8080 "$@"
