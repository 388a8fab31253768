#!/usr/bin/env bash
# Does a 2 GiB container survive the worst scenes the default budget admits?
#   bench/container-memory.sh [LIMIT_MIB=2048] [build/trompe]
# Starts `trompe serve` with default flags (2 workers, the default --max-scene-memory) in a memory
# cgroup of LIMIT_MIB (v2 memory.max or v1 memory.limit_in_bytes; as root), renders the costliest
# admitted scenes two at a time, three rounds, and reports each answer, the cgroup's peak and its
# OOM kills. Fails if the server ends or an admitted scene is lost to the OOM killer.
set -euo pipefail
cd "$(dirname "$0")/.."
limit_mib="${1:-2048}"
trompe="$(realpath "${2:-build/trompe}")"
if [ -f /sys/fs/cgroup/cgroup.controllers ]; then
  cg=/sys/fs/cgroup/trompe-bench-$$; mkdir "$cg"; echo $((limit_mib << 20)) > "$cg/memory.max"; echo 0 > "$cg/memory.swap.max" 2>/dev/null || true
  peak_file="$cg/memory.peak"; oom() { grep -E '^oom_kill ' "$cg/memory.events" | awk '{print $2}'; }
else
  cg=/sys/fs/cgroup/memory/trompe-bench-$$; mkdir "$cg"; echo $((limit_mib << 20)) > "$cg/memory.limit_in_bytes"
  echo $((limit_mib << 20)) > "$cg/memory.memsw.limit_in_bytes" 2>/dev/null || true
  peak_file="$cg/memory.max_usage_in_bytes"; oom() { grep -E '^oom_kill ' "$cg/memory.oom_control" | awk '{print $2}'; }
fi
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
log=$(mktemp)
bash -c "echo \$\$ > $cg/cgroup.procs && exec '$trompe' serve --port $port ${SERVE_FLAGS:-}" 2> "$log" &
server=$!
cleanup() { kill -INT "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true; sleep 0.5; rmdir "$cg" 2>/dev/null || true; rm -f "$log"; }
trap cleanup EXIT
for _ in $(seq 100); do curl -sf "localhost:$port/readyz" > /dev/null && break; sleep 0.1; done
echo "cgroup $cg: ${limit_mib} MiB; $(grep -m1 listening "$log")"
status=0
budget=$(grep -m1 -o '[0-9]* MiB per render' "$log" | awk '{print $1 * 1048576}')
BENCH="$PWD/bench" PORT=$port BUDGET=$budget /usr/bin/python3 - <<'PY' || status=1
import concurrent.futures, http.client, json, os, sys
port = int(os.environ["PORT"])
budget = int(os.environ["BUDGET"])  # bytes per render, from the server's start line
sys.path.insert(0, os.environ["BENCH"])
from soak import costliest_scenes  # the costliest scenes of four kinds the budget still admits (97 % of it)
scenes = costliest_scenes(budget)
def render(name):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=300)
    c.request("POST", "/v1/render", body=scenes[name], headers={"Content-Type": "application/json"})
    r = c.getresponse(); body = r.read()
    return name, r.status, (json.loads(body).get("detail", "")[:90] if r.status != 200 else f"{len(body)} bytes")
lost = 0
with concurrent.futures.ThreadPoolExecutor(2) as pool:
    for round in range(3):
        for name, status, what in pool.map(render, list(scenes)):
            print(f"round {round + 1}: {name:26s} {status} {what}")
            lost += status not in (200, 422)
raise SystemExit(1 if lost else 0)
PY
kill -0 "$server" 2>/dev/null && echo "server alive" || { echo "server ENDED"; status=1; }
echo "cgroup peak $(( $(cat "$peak_file") >> 20 )) MiB of ${limit_mib} MiB; OOM kills: $(oom)"
[ "$(oom)" = 0 ] || status=1
exit $status
