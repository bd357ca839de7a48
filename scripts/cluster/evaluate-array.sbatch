#!/usr/bin/env bash
# A sharded Lakewatch evaluation as a Slurm job array: task i of N runs shard i
# (lakewatch evaluate --shard slurm), each writes its partial result; merge them after:
#
#   sbatch --array=0-15 scripts/cluster/evaluate-array.sbatch configs/eval/paper-table4.json results/
#   lakewatch merge results/part-*.json --json results/table4.json
#
# Each task runs the container built from the Dockerfile. LAKEWATCH_RUN says how: by
# default Apptainer on the image (docker build -t lakewatch . ; apptainer build
# lakewatch.sif docker-daemon://lakewatch:latest); set LAKEWATCH_RUN=build/lakewatch to
# use a binary on shared storage instead. Extra arguments after the two go to evaluate.
#SBATCH --job-name=lakewatch-eval
#SBATCH --cpus-per-task=1
#SBATCH --output=lakewatch-eval-%A_%a.out
set -euo pipefail
suite=${1:?usage: sbatch --array=0-N evaluate-array.sbatch SUITE.json OUTDIR [evaluate flags]}
out=${2:?usage: sbatch --array=0-N evaluate-array.sbatch SUITE.json OUTDIR [evaluate flags]}
shift 2
run=${LAKEWATCH_RUN:-apptainer exec --bind "$PWD" lakewatch.sif /opt/lakewatch/build/lakewatch}
mkdir -p "$out"
# One thread per task: Slurm gives each task its own CPU.
exec $run evaluate --config "$suite" --threads 1 --quiet "$@" \
  --shard slurm --partial "$out/part-${SLURM_ARRAY_TASK_ID}.json"
