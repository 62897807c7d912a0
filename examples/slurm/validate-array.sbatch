#!/bin/bash
# The Monte Carlo validation as a Slurm job array: one shard per array task, then a
# merge job that runs once every shard has succeeded. Submit both with
#
#   bash examples/slurm/validate-array.sbatch submit
#
# which runs
#
#   jid=$(sbatch --parsable --array=0-$((SHARDS - 1)) examples/slurm/validate-array.sbatch)
#   sbatch --dependency=afterok:$jid examples/slurm/validate-array.sbatch merge
#
# Settings (environment, exported to the jobs): SHARDS (default 8), SAMPLES (2000),
# SEED (1), SCENARIO (paper-smc), OUT (out/validate), NSWRIST (the `nswrist` binary,
# default `nswrist` on PATH; build it with `cargo build --release`), QUICK (1 for the
# --quick setting of `cargo xtask validate`; default 0).
#
# JOB=workspace runs the workspace analysis instead (`nswrist workspace`, the default
# wrist unless GEOMETRY names a file; GRID, default 41,41,37): each array task computes
# its poses k = I (mod N), the merge writes the maps and the report of one run.
#SBATCH --job-name=nswrist-validate
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=nswrist-validate-%A_%a.log
set -euo pipefail

SHARDS=${SHARDS:-8}
SAMPLES=${SAMPLES:-2000}
SEED=${SEED:-1}
SCENARIO=${SCENARIO:-paper-smc}
OUT=${OUT:-out/validate}
NSWRIST=${NSWRIST:-nswrist}
QUICK=${QUICK:-0}
JOB=${JOB:-validate}
GRID=${GRID:-41,41,37}
GEOMETRY=${GEOMETRY:-}
export SHARDS SAMPLES SEED SCENARIO OUT NSWRIST QUICK JOB GRID GEOMETRY
quick=()
if [ "$QUICK" = 1 ]; then quick=(--quick); fi
geometry=()
if [ -n "$GEOMETRY" ]; then geometry=(--geometry "$GEOMETRY"); fi
case "$JOB" in
  validate | workspace) ;;
  *) echo "JOB must be validate or workspace, not $JOB" >&2; exit 2 ;;
esac

case "${1:-shard}" in
  submit)
    jid=$(sbatch --parsable --export=ALL --array=0-$((SHARDS - 1)) "$0")
    sbatch --export=ALL --dependency=afterok:"$jid" "$0" merge
    ;;
  shard)
    # One array task: shard SLURM_ARRAY_TASK_ID of SHARDS, written as
    # $OUT/parts/partial-I-of-N.json.
    : "${SLURM_ARRAY_TASK_ID:?run as an array task (sbatch --array=0-$((SHARDS - 1)))}"
    if [ "$JOB" = workspace ]; then
      exec "$NSWRIST" workspace --grid "$GRID" "${geometry[@]}" \
        --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT/parts"
    fi
    "$NSWRIST" validate --samples "$SAMPLES" --seed "$SEED" --scenario "$SCENARIO" "${quick[@]}" \
      --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT/parts"
    ;;
  merge)
    # After every array task: the report of one run, byte for byte (but wall clock).
    "$NSWRIST" "$JOB" merge "$OUT/parts" --out "$OUT"
    ;;
  *)
    echo "usage: $0 [submit|shard|merge]" >&2
    exit 2
    ;;
esac
