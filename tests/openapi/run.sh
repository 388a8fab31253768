#!/usr/bin/env bash
# The OpenAPI document as a client saves it: fetched from a real `trompe serve`, written to a file
# and linted offline by Redocly CLI (npm, pinned by package-lock.json to 1.34, the last for Node.js 18, which Debian 12 has; installed when missing) with
# its recommended ruleset; what remains is in lint-ignore.yaml with its reasons. Also checks that
# the saved copy has no reference to the live server and that the linter fails a broken copy.
# Usage: tests/openapi/run.sh TROMPE_BINARY
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
trompe="$(realpath "$1")"
cd "$here"
[ -x node_modules/.bin/redocly ] || npm ci --no-audit --no-fund --loglevel=error >/dev/null
export REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true NO_UPDATE_NOTIFIER=1
work="$(mktemp -d)"
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$trompe" serve --port "$port" --workers 1 >"$work/serve.log" 2>&1 &
server=$!
trap 'kill -INT $server 2>/dev/null || true; wait $server 2>/dev/null || true; rm -rf "$work"' EXIT
for _ in $(seq 1 1200); do curl -fs "http://127.0.0.1:$port/healthz" >/dev/null 2>&1 && break; sleep 0.05; done
curl -fs "http://127.0.0.1:$port/v1/openapi.json" -o "$work/openapi.json"
cp redocly.yaml "$work/redocly.yaml"
cp lint-ignore.yaml "$work/.redocly.lint-ignore.yaml"
if grep -q '"\$ref": "/' "$work/openapi.json"; then echo "the saved copy still refers to the live server:"; grep -n '"\$ref": "/' "$work/openapi.json"; exit 1; fi
(cd "$work" && "$here/node_modules/.bin/redocly" lint --config redocly.yaml --format=summary openapi.json) 2>&1 | grep -v '[║╔╚]'
# Problems outside the ignore file fail the lint: the same copy with one unresolvable reference.
mkdir "$work/broken"
cp "$work/redocly.yaml" "$work/.redocly.lint-ignore.yaml" "$work/broken/"
sed '0,/"#\/components\/schemas\/Scene"/s||"#/components/schemas/Nowhere"|' "$work/openapi.json" > "$work/broken/openapi.json"
cmp -s "$work/openapi.json" "$work/broken/openapi.json" && { echo "the broken copy is not broken"; exit 1; }
if (cd "$work/broken" && "$here/node_modules/.bin/redocly" lint --config redocly.yaml openapi.json >/dev/null 2>&1); then
  echo "the linter accepted an unresolvable \$ref"; exit 1
fi
echo "a copy with an unresolvable \$ref is rejected"
