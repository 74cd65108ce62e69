#!/bin/bash
# One mcrender render split over a Slurm job array: task i renders samples
# [i·SPP/N, (i+1)·SPP/N) of every pixel into part-i.state; a dependent job
# merges the parts into one image (bit for bit the single render of SPP spp).
#
# Submit from a directory every node can read and write (the scene, the
# mcrender binary and the parts live there):
#
#   sbatch --array=0-15 docs/cluster/slurm.sh              # the 16 render tasks
#   sbatch --dependency=afterok:<JOBID> docs/cluster/slurm.sh merge
#
# or both at once with `docs/cluster/slurm.sh submit`. Settings by environment
# (exported to the tasks by sbatch): SCENE, SPP, TASKS, SEED, OUT, MCRENDER,
# EXTRA (more `mcrender render` options, the same for every task).
#SBATCH --job-name=mcrender
#SBATCH --cpus-per-task=16
#SBATCH --time=02:00:00
#SBATCH --output=mcrender-%A_%a.log
# Slurm requeues a preempted task; --requeue with --resume below continues it
# from its last checkpoint instead of from scratch.
#SBATCH --requeue
set -euo pipefail

SCENE=${SCENE:-scene.xml}
SPP=${SPP:-4096}
TASKS=${TASKS:-16}
SEED=${SEED:-0}
OUT=${OUT:-render.exr}
MCRENDER=${MCRENDER:-mcrender}
EXTRA=${EXTRA:-}

case "${1:-render}" in
submit)
    job=$(sbatch --parsable --array=0-$((TASKS - 1)) "$0")
    sbatch --dependency="afterok:${job%%;*}" --cpus-per-task=1 "$0" merge
    ;;
render)
    i=${SLURM_ARRAY_TASK_ID:?run under sbatch --array=0-$((TASKS - 1))}
    start=$((i * SPP / TASKS))
    end=$(((i + 1) * SPP / TASKS))
    part="part-$i.state"
    resume=()
    # A requeued task continues its own checkpoint.
    if [[ -f $part ]]; then resume=(--resume "$part"); fi
    # shellcheck disable=SC2086 # EXTRA is a list of options
    "$MCRENDER" render "$SCENE" --seed "$SEED" --spp-range "$start..$end" \
        --threads "${SLURM_CPUS_PER_TASK:-1}" \
        --checkpoint "$part" --checkpoint-every 300 "${resume[@]}" \
        -o "part-$i.exr" $EXTRA
    ;;
merge)
    parts=()
    for ((i = 0; i < TASKS; i++)); do parts+=("part-$i.state"); done
    "$MCRENDER" merge "${parts[@]}" -o "$OUT" --variance "${OUT%.*}.variance.exr" \
        --state merged.state
    ;;
*)
    echo "usage: $0 [submit|render|merge]" >&2
    exit 2
    ;;
esac
