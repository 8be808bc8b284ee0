#!/bin/bash
# One population per task of a Slurm job array: `spikewalk evolve --population-index I` into a
# run directory shared by all tasks, then `spikewalk merge DIR`. Submit it as it is, from the
# project root (or wherever SPIKEWALK_BIN and the run directory are found):
#
#   sbatch --array=0-29 slurm/evolve-array.sbatch        # the paper's 30 populations, seed 42
#   SPIKEWALK_SEED=7 SPIKEWALK_OUT=runs/s7 sbatch --array=0-29 slurm/evolve-array.sbatch --no-viz
#   sbatch --dependency=afterany:<jobid> --wrap "target/release/spikewalk merge runs/paper-seed42"
#
# Arguments after the file name are extra `spikewalk evolve` flags, the same for every task
# (--populations, --generations, --steps, --no-viz, ...). Environment variables, read at
# submission (sbatch exports the environment to the job):
#   SPIKEWALK_PRESET  preset name or config file               [paper]
#   SPIKEWALK_SEED    base seed of the run                     [42]
#   SPIKEWALK_OUT     run directory shared by the tasks        [runs/<preset>-seed<seed>]
#   SPIKEWALK_BIN     the spikewalk binary  [target/release/spikewalk if built, else target/debug/spikewalk]
# Relative paths are taken from the directory sbatch was run in.
#
# A task whose population has a checkpoint continues it (--resume) and loses at most its
# generation in flight: Slurm restarts a requeued task (node failure, preemption, scontrol
# requeue) by itself; a timed-out, cancelled or failed one is submitted again with the same
# command (a finished task returns at once). spikewalk runs as the job's own process (exec),
# so the SIGTERM that Slurm sends on a requeue, a preemption, the time limit or
# `scancel --full --signal=TERM` reaches it: it drops the generation in flight, keeps the last
# complete one and exits with status 143.
#
# The time limit: a task evaluates generations x popsize episodes; generations x popsize x
# `spikewalk bench`'s "episode latency, one thread" on a node bounds it from above
# (docs/runs.md §3.1). Override it with sbatch --time.
#SBATCH --job-name=spikewalk
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "error: submit this file as a job array: sbatch --array=0-<populations - 1> $0" >&2
    exit 2
fi
cd "${SLURM_SUBMIT_DIR:-.}"

preset="${SPIKEWALK_PRESET:-paper}"
seed="${SPIKEWALK_SEED:-42}"
out="${SPIKEWALK_OUT:-runs/$(basename "${preset%.*}")-seed${seed}}"
bin="${SPIKEWALK_BIN:-}"
if [ -z "$bin" ]; then
    bin=target/debug/spikewalk
    if [ -x target/release/spikewalk ]; then bin=target/release/spikewalk; fi
fi
if [ ! -x "$bin" ]; then
    echo "error: no spikewalk binary at $bin (in $PWD): build it (cargo build --release) or set SPIKEWALK_BIN" >&2
    exit 2
fi

index="$SLURM_ARRAY_TASK_ID"
resume=()
if [ -f "$out/population_${index}/checkpoint" ]; then resume=(--resume); fi
echo "== $(date -u +%FT%TZ) job ${SLURM_JOB_ID} (array ${SLURM_ARRAY_JOB_ID}_${index}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname -s): population $index into $out${resume[*]:+ (--resume: continuing its checkpoint)}"
exec "$bin" evolve --preset "$preset" --seed "$seed" --out "$out" \
    --population-index "$index" --threads "${SLURM_CPUS_PER_TASK:-1}" "${resume[@]}" "$@"
