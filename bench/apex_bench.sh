#!/usr/bin/env bash
# Ape-X throughput on this machine: environment steps per second that K = 1 and K = 2
# local actors feed one learner (lakewatch train --actors K), against single-process
# training with the same budget (the baseline, same run). Usage: bench/apex_bench.sh [BUILD_DIR] [EPISODES]
set -euo pipefail
build=${1:-build}
episodes=${2:-200}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/config.json" <<JSON
{"episodes": $episodes, "batch_size": 128, "learning_starts": 0, "replay": {"capacity": 100000},
 "eval": {"every": 0}, "checkpoint_every": 0}
JSON
for k in 1 2; do
  echo "== --actors $k"
  "$build/lakewatch" train --config "$work/config.json" --out "$work/apex$k" --actors "$k" --quiet | grep "learner:"
done
echo "== single process (baseline)"
start=$(date +%s.%N)
"$build/lakewatch" train --config "$work/config.json" --out "$work/single" --quiet > /dev/null
end=$(date +%s.%N)
steps=$(awk -F, 'NR > 1 {s += $7} END {print s}' "$work/single/log.csv")
echo "single process: $steps environment steps in $(echo "$end - $start" | bc) s ($(echo "$steps / ($end - $start)" | bc) steps/s)"
