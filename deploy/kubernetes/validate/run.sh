#!/usr/bin/env bash
# The manifests' test: installs the validator from package-lock.json when missing (npm registry),
# validates every manifest, and checks that the validator does reject a broken one.
set -euo pipefail
cd "$(dirname "$0")"
[ -d node_modules/kubernetes-models ] || npm ci --no-audit --no-fund --loglevel=error >/dev/null
node validate.mjs ../*.yaml
broken=$(mktemp --suffix=.yaml); trap 'rm -f "$broken"' EXIT
sed 's/^  replicas: 2$/  replicas: "two"/' ../deployment.yaml > "$broken"
if node validate.mjs "$broken" >/dev/null; then echo "the validator accepted replicas: \"two\""; exit 1; fi
echo "a broken Deployment is rejected"
