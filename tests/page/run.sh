#!/usr/bin/env bash
# The page test (page_test.mjs) in Debian's headless Chromium: playwright-core from npm, pinned by
# package-lock.json to 1.60 (the last for Node.js 18, Debian 12's), installed when missing.
# Usage: tests/page/run.sh TROMPE_BINARY [SCREENSHOT_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
export TROMPE_BINARY="$(realpath "$1")" SCREENSHOTS="${2:-$(mktemp -d)}"
cd "$here"
[ -d node_modules/playwright-core ] || npm ci --no-audit --no-fund --loglevel=error >/dev/null
command -v chromium >/dev/null || { echo "chromium is not installed (scripts/install-deps.sh installs it)"; exit 1; }
node --test --test-reporter=spec page_test.mjs
echo "screenshots: $SCREENSHOTS"
