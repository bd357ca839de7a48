#!/usr/bin/env bash
# The server's HTTP throughput with wrk on loopback (issue target: a cached JSON GET
# >= 10 000 req/s with 32 connections). Starts `lakewatch serve` on a scratch data
# folder, runs wrk against GET /api/v1/maps (answered from memory) and GET /healthz,
# then stops the server. Usage: bench/http_bench.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
build=${1:-build}
seconds=${2:-10}
data=$(mktemp -d)
port=18480
"$build/lakewatch" serve --port "$port" --ws-port $((port + 1)) --data-dir "$data" > "$data/serve.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true; wait $server 2>/dev/null || true; rm -rf "$data"' EXIT
for _ in $(seq 100); do
  curl -sf "http://127.0.0.1:$port/healthz" > /dev/null 2>&1 && break
  sleep 0.1
done
for path in /api/v1/maps /healthz; do
  echo "== GET $path (wrk -t2 -c32 -d${seconds}s)"
  wrk -t2 -c32 -d"${seconds}s" "http://127.0.0.1:$port$path" | grep -E "Requests/sec|Latency|Non-2xx"
done
