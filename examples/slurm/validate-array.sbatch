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
export SHARDS SAMPLES SEED SCENARIO OUT NSWRIST QUICK
quick=()
if [ "$QUICK" = 1 ]; then quick=(--quick); fi

case "${1:-shard}" in
  submit)
    jid=$(sbatch --parsable --export=ALL --array=0-$((SHARDS - 1)) "$0")
    sbatch --export=ALL --dependency=afterok:"$jid" "$0" merge
    ;;
  shard)
    # One array task: shard SLURM_ARRAY_TASK_ID of SHARDS, written as
    # $OUT/parts/partial-I-of-N.json.
    : "${SLURM_ARRAY_TASK_ID:?run as an array task (sbatch --array=0-$((SHARDS - 1)))}"
    "$NSWRIST" validate --samples "$SAMPLES" --seed "$SEED" --scenario "$SCENARIO" "${quick[@]}" \
      --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT/parts"
    ;;
  merge)
    # After every array task: the report of one run, byte for byte (but wall clock).
    "$NSWRIST" validate merge "$OUT/parts" --out "$OUT"
    ;;
  *)
    echo "usage: $0 [submit|shard|merge]" >&2
    exit 2
    ;;
esac
