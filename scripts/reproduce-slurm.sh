#!/usr/bin/env bash
# Section VI on a Slurm cluster: one calibration job, one array task per shard, then one merge job.
#   sbatch scripts/reproduce-slurm.sh calibrate OUT                                   # -> JOB0
#   sbatch --dependency=afterok:JOB0 --array=0-19 scripts/reproduce-slurm.sh run OUT  # -> JOB1
#   sbatch --dependency=afterok:JOB1 scripts/reproduce-slurm.sh merge OUT 20
# The calibration runs once (OUT/calibration) and every shard reuses it (--calibration-from),
# instead of each shard running it again. Each shard folder is OUT/shard<i>; a task that dies
# is resubmitted as is and resumes.
# `merge` writes OUT/merged: the same report, byte for byte, as one process would.
# A study instead of the shipped tables (e.g. the multiverse's screenings): set
#   MPPI_JUMP_EXPERIMENTS="experiments/multiverse/table1-R1-screening.json ..." for all three jobs.
# Not run in CI (no Slurm here); tests/reproduce/test_pipeline.sh runs the same commands
# under GNU parallel.
#SBATCH --job-name=mppi-jump-reproduce
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
set -euo pipefail
bin=${MPPI_JUMP:-./build/app/mppi-jump}
mode=$1 out=$2
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2206  # the list is split on spaces on purpose
targets=(table1 table2)
[ -z "${MPPI_JUMP_EXPERIMENTS:-}" ] || targets=(table1 --experiment ${MPPI_JUMP_EXPERIMENTS})
case "$mode" in
  calibrate)
    "$bin" reproduce "${targets[@]}" --calibration-only --out "$out/calibration" ;;
  run)
    i=${SLURM_ARRAY_TASK_ID:?run this as an array job}
    n=${SLURM_ARRAY_TASK_COUNT:?run this as an array job}
    "$bin" reproduce "${targets[@]}" --shard "$i/$n" --out "$out/shard$i" --calibration-from "$out/calibration" ;;
  merge)
    n=$3
    from=()
    for ((i = 0; i < n; ++i)); do from+=(--from "$out/shard$i"); done
    "$bin" reproduce merge --out "$out/merged" "${from[@]}" ;;
  *) echo "usage: $0 calibrate OUT | run OUT | merge OUT N" >&2; exit 2 ;;
esac
