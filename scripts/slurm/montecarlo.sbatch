#!/usr/bin/env bash
# One shard of a sharded Monte Carlo (`xtask montecarlo --shard K/N`), as a SLURM array job:
# array task K runs the sets k with k % N == K-1 and writes $OUT/montecarlo-shard-K-of-N/.
# merge.sbatch joins the parts into $OUT/montecarlo/; submit.sh submits both.
#
#   sbatch scripts/slurm/montecarlo.sbatch                 # from the repository root
#   SETS=600 OUT=/scratch/mc sbatch --array=1-10 scripts/slurm/montecarlo.sbatch
#
# Environment (sbatch passes the submitting shell's environment to the job):
#   REPO        the repository (default: the folder sbatch was run from, $SLURM_SUBMIT_DIR)
#   XTASK       the built binary (default: $REPO/target/debug/xtask, what `cargo xtask` builds)
#   SETS        parameter sets in the whole run (default 10000)
#   SHARDS      N, the number of parts (default: the array's size, $SLURM_ARRAY_TASK_COUNT).
#               Set it when resubmitting only some tasks (`SHARDS=100 sbatch --array=7,42 ...`):
#               the array's size is then not the split.
#   OUT         output folder, on a file system every node sees (default $REPO/results/slurm-$SETS)
#   EXPERIMENT  experiment file (default: $REPO/experiments/montecarlo.json)
#   PARAMS      base parameters (default: the model as shipped)
#   SEED        seed (default: the experiment's)
#
# Time. One set is 6 solves (3 postures x 2 loads); on the development machine (2 cores, the
# dev profile, which is optimised) a set takes about 0.43 s on one core, 0.23 s with two rayon
# threads. 10,000 sets over 100 tasks = 100 sets per task: ~45 s on one CPU, ~25 s on two,
# plus ~0.1 s start-up; the whole run is ~72 core-minutes. --time below leaves a wide margin for
# slower or busier nodes: scale it with SETS/SHARDS (about 0.5 s per set per CPU, times 4).
# Memory: a 100-set shard peaks at ~45 MB resident; 1 GB is plenty.
#
# --allow-failures: a solve that does not converge is data, not a crash. The shard still
# writes its part, lists the failure in its summary.json and the scene in failed/, and merge
# carries every part's failures into the merged summary.json and failed/. Without it a task
# whose shard had one failed solve would exit 3: the array would look failed although its part
# is complete. A task that exits non-zero with this flag is a real error (bad input, crash,
# time limit, node failure) and leaves no part (parts are written under a temporary name and
# renamed when complete), which merge then names as missing.
#
#SBATCH --job-name=extensor-mc
#SBATCH --array=1-100
#SBATCH --cpus-per-task=2
#SBATCH --mem=1G
#SBATCH --time=00:15:00
#SBATCH --output=extensor-mc-%A_%a.out
# Site-specific lines go here (or on the sbatch command line), e.g.:
# #SBATCH --partition=compute
# #SBATCH --account=myproject

set -euo pipefail

# module load ...   # nothing needed by the binary itself; add your site's modules here

REPO=${REPO:-${SLURM_SUBMIT_DIR:-$PWD}}
XTASK=${XTASK:-$REPO/target/debug/xtask}
SETS=${SETS:-10000}
OUT=${OUT:-$REPO/results/slurm-$SETS}
task=${SLURM_ARRAY_TASK_ID:?"not an array task: submit with sbatch --array=1-N"}
SHARDS=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?"SLURM_ARRAY_TASK_COUNT unset: set SHARDS"}}

if [ ! -x "$XTASK" ]; then
  echo "error: $XTASK is not an executable; build it (cargo build -p xtask) or set XTASK" >&2
  exit 2
fi
if [ "$task" -lt 1 ] || [ "$task" -gt "$SHARDS" ]; then
  echo "error: array task $task is outside 1..$SHARDS (the array must be 1-N, or set SHARDS=N)" >&2
  exit 2
fi

# The binary parallelises over the shard's sets with rayon: one thread per allocated CPU.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

args=(montecarlo --sets "$SETS" --shard "$task/$SHARDS" --out "$OUT" --allow-failures)
args+=(--experiment "${EXPERIMENT:-$REPO/experiments/montecarlo.json}")
if [ -n "${PARAMS:-}" ]; then args+=(--params "$PARAMS"); fi
if [ -n "${SEED:-}" ]; then args+=(--seed "$SEED"); fi

echo "extensor-mc: job ${SLURM_ARRAY_JOB_ID:-?}_$task on $(hostname), $RAYON_NUM_THREADS thread(s), $(date -Is)"
echo "+ $XTASK ${args[*]}"
start=$(date +%s)
"$XTASK" "${args[@]}"
echo "extensor-mc: shard $task/$SHARDS done in $(( $(date +%s) - start )) s -> $OUT/montecarlo-shard-$task-of-$SHARDS"
