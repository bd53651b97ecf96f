#!/bin/sh
# The CLI against a real taskseq-server: health, a solve, workspaces, info; then SIGTERM.
# Usage: cli_remote_test.sh TASKSEQ TASKSEQ_SERVER EXAMPLES_DIR
set -eu
taskseq=$1
server_bin=$2
examples=$3
tmp=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$server_bin" --listen 127.0.0.1:0 --cache-dir "$tmp/cache" >"$tmp/out" 2>"$tmp/log" &
pid=$!
for _ in $(seq 100); do
  grep -q "listening on" "$tmp/out" && break
  sleep 0.1
done
address=$(sed -n 's/^listening on //p' "$tmp/out")
test -n "$address"
test "$("$taskseq" health --server "$address")" = SERVING
"$taskseq" solve "$examples/planar_rr.json" --server "$address" --out "$tmp/result.json" |
  grep "21 of 30 tasks reached, 9 unreachable"
# result.json is the result message in the protobuf JSON mapping: it parses back as one.
/usr/bin/python3 - "$tmp/result.json" "$examples/.." "$tmp/stubs" <<'PY'
import os, sys
result_path, source, stubs = sys.argv[1:]
sys.path.insert(0, os.path.join(source, "tests", "server"))
import taskseq_stubs
os.makedirs(stubs)
m = taskseq_stubs.load(os.path.join(source, "proto"), stubs)
with open(result_path) as f:
    r = m.json_format.Parse(f.read(), m.jobs.SolveResult())
assert len(r.stops) == 21 and len(r.legs) == 21 and r.cost > 18, (len(r.stops), r.cost)
assert r.timings[0].stage == "model" and r.stats.tasks == 30, (r.timings[0], r.stats)
PY
"$taskseq" workspace list --server "$address" | grep -q " 2 joints "
"$taskseq" info --server "$address" | grep -q "1 completed"
# An unknown workspace: exit 2 and a one-line message naming it.
set +e
message=$("$taskseq" workspace delete 0123456789abcdef0123456789abcdef --server "$address" 2>&1)
code=$?
set -e
test "$code" -eq 2
echo "$message" | grep -q "workspace_id: no workspace '0123456789abcdef0123456789abcdef'"
kill -TERM "$pid"
wait "$pid"
grep -q "stopped" "$tmp/log"
echo "cli against the server: OK"
