#!/usr/bin/env bash
# Several `trompe serve` instances on loopback behind HAProxy (Debian's haproxy package).
# Usage: deploy/scale-out/run.sh [--instances N] [--port P] [--base-port B] [-- SERVE FLAGS...]
#   N instances (default 3) on 127.0.0.1:B+1 ... B+N (default B = 18080), HAProxy on
#   127.0.0.1:P (default 8080). Flags after -- go to every `trompe serve`.
# State in $TROMPE_LB_STATE (default a new temporary folder): haproxy.cfg, haproxy.sock (the stats
# and admin socket), instance-K.pid, instance-K.log, instance-K.exit (its exit status, once it
# ended), haproxy.pid, haproxy.log. Stops everything on SIGTERM/SIGINT.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
trompe="${TROMPE:-$here/../../build/trompe}"
instances=3 port=8080 base=18080 serve=()
while [ $# -gt 0 ]; do
  case "$1" in
    --instances) instances="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --base-port) base="$2"; shift 2 ;;
    --) shift; serve=("$@"); break ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
haproxy="$(command -v haproxy || echo /usr/sbin/haproxy)"
[ -x "$haproxy" ] || { echo "run.sh: haproxy is not installed (apt-get install haproxy)" >&2; exit 2; }
export TROMPE_LB_STATE="${TROMPE_LB_STATE:-$(mktemp -d)}" TROMPE_LB_PORT="$port"
state="$TROMPE_LB_STATE"
stop() {
  trap - TERM INT EXIT
  for f in "$state"/instance-*.pid "$state"/haproxy.pid; do [ -e "$f" ] && kill -TERM "$(cat "$f")" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap 'stop; exit 0' TERM INT
trap stop EXIT
cp "$here/haproxy.cfg" "$state/haproxy.cfg"
for k in $(seq 1 "$instances"); do
  p=$((base + k))
  echo "    server t$k 127.0.0.1:$p" >>"$state/haproxy.cfg"
  (
    "$trompe" serve --host 127.0.0.1 --port "$p" "${serve[@]}" >"$state/instance-$k.log" 2>&1 &
    echo $! >"$state/instance-$k.pid"
    status=0; wait $! || status=$?
    echo "$status" >"$state/instance-$k.exit"
  ) &
done
"$haproxy" -db -f "$state/haproxy.cfg" >"$state/haproxy.log" 2>&1 &
lb=$!; echo $lb >"$state/haproxy.pid"
echo "scale-out: HAProxy on 127.0.0.1:$port in front of $instances instances on 127.0.0.1:$((base + 1))-$((base + instances)); state in $state"
wait $lb || true # HAProxy ended: stop the rest
