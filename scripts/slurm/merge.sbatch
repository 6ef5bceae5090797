#!/usr/bin/env bash
# The merge step of a sharded Monte Carlo: joins $OUT/montecarlo-shard-*-of-N/ into
# $OUT/montecarlo/, byte for byte what one unsharded run of the same experiment, seed and
# number of sets writes (tables and summary.json; run.json records the merge instead).
# merge reads only the montecarlo-shard-* folders of $OUT, so writing $OUT/montecarlo beside
# them (and logs in $OUT/logs) is fine.
#
# Submit it after the array job (submit.sh does):
#   sbatch --dependency=afterany:ARRAY_JOB_ID scripts/slurm/merge.sbatch
#
# afterany, not afterok: the array tasks run with --allow-failures, so a task exits non-zero
# only on a real error and then leaves no part. With afterok such an error would leave this job
# pending forever (DependencyNeverSatisfied) until someone cancels it; with afterany it runs,
# and merge itself is the check: it refuses to write anything unless shards 1..N are each
# there exactly once, from the same run, and names the missing ones. This script then prints
# the command that reruns just those tasks; after they finish, submit this script again.
#
# Environment: REPO, XTASK, SETS, OUT as in montecarlo.sbatch; SHARDS (optional) for the
# missing-shard hint.
#
# Time and memory: merging 100 sets takes ~0.3 s and ~40 MB; 10,000 sets, seconds and well
# under 1 GB (it reruns only the nominal solves and rewrites the tables).
#
#SBATCH --job-name=extensor-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:15:00
#SBATCH --output=extensor-merge-%j.out
# #SBATCH --partition=compute
# #SBATCH --account=myproject

set -euo pipefail

# module load ...

REPO=${REPO:-${SLURM_SUBMIT_DIR:-$PWD}}
XTASK=${XTASK:-$REPO/target/debug/xtask}
SETS=${SETS:-10000}
OUT=${OUT:-$REPO/results/slurm-$SETS}

if [ ! -x "$XTASK" ]; then
  echo "error: $XTASK is not an executable; build it (cargo build -p xtask) or set XTASK" >&2
  exit 2
fi
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

echo "extensor-merge: job ${SLURM_JOB_ID:-?} on $(hostname), $(date -Is)"
echo "+ $XTASK merge $OUT --out $OUT"
if ! "$XTASK" merge "$OUT" --out "$OUT"; then
  if [ -n "${SHARDS:-}" ]; then
    missing=()
    for ((k = 1; k <= SHARDS; k++)); do
      [ -f "$OUT/montecarlo-shard-$k-of-$SHARDS/summary.json" ] || missing+=("$k")
    done
    if [ ${#missing[@]} -gt 0 ]; then
      list=$(IFS=,; echo "${missing[*]}")
      echo "extensor-merge: shards missing: $list; see their logs, then rerun them with" >&2
      echo "  SETS=$SETS SHARDS=$SHARDS OUT=$OUT sbatch --array=$list $REPO/scripts/slurm/montecarlo.sbatch" >&2
      echo "and submit merge.sbatch again once they are done." >&2
    fi
  fi
  exit 1
fi

# merge's own last line gives the counts of shards, sets, solves and failed solves; the
# failures are listed in summary.json ("failures") and their scenes are in failed/.
echo "extensor-merge: wrote $OUT/montecarlo, $(date -Is)"
