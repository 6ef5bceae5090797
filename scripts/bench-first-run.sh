#!/usr/bin/env bash
# What a newcomer waits for: from a fresh clone of this repository in a temporary folder,
# with its own target directory, the time to the first `cargo xtask reproduce-paper` result
# (build included), then to `cargo test --workspace` passing (reusing that build), the size
# of the binary, and the whole-process time of one solve (median of ten runs).
#
#   scripts/bench-first-run.sh [REV]      # REV defaults to HEAD; needs git, cargo, awk
#
# Prints a table for the README. Leaves nothing behind (the clone is removed at the end;
# set KEEP=1 to keep it).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
rev="${1:-HEAD}"
work="$(mktemp -d /tmp/extensor-first-run.XXXXXX)"
cleanup() { if [ "${KEEP:-0}" != 1 ]; then rm -rf "$work"; fi; }
trap cleanup EXIT
git clone -q --no-hardlinks "$repo" "$work/extensor"
cd "$work/extensor"
git checkout -q "$rev"
export CARGO_TARGET_DIR="$work/target"
now() { date +%s.%N; }
t0=$(now)
cargo xtask reproduce-paper > "$work/reproduce.log" 2>&1
t1=$(now)
cargo test --workspace > "$work/test.log" 2>&1
t2=$(now)
bin="$CARGO_TARGET_DIR/debug/xtask"
size=$(stat -c %s "$bin")
"$bin" scene --model trivial --posture extension --load 2.9 --out "$work/scene.json" 2> /dev/null
"$bin" scene --model demo --posture extension --load 2.9 --out "$work/demo.json" 2> /dev/null
# The full model divided into elements 1.78 times as long: 456 free nodes.
"$bin" scene --model full --posture extension --load 2.9 --element-scale 1.78 \
  --out "$work/s456.json" 2> /dev/null
median() { # median wall time (ms) of ten runs of "$@", timed by bash's own clock (no fork)
  local times=()
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    local a b
    a=${EPOCHREALTIME/[.,]/}; "$@" > /dev/null 2>&1; b=${EPOCHREALTIME/[.,]/}
    times+=($(( b - a )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{v[NR]=$1} END {printf "%.1f", (v[5]+v[6])/2000}'
}
solve_trivial=$(median "$bin" solve "$work/scene.json" --out "$work/solved.json")
solve_demo=$(median "$bin" solve "$work/demo.json" --out "$work/demo_solved.json")
solve_456=$(median "$bin" solve "$work/s456.json" --out "$work/s456_solved.json")
# Solve, read and write of the 456-node scene as the command reports them (the run with
# the median solve of ten).
parts_456=$(for _ in 1 2 3 4 5 6 7 8 9 10; do
  "$bin" solve "$work/s456.json" --out "$work/s456_solved.json" 2>&1 |
    sed -E 's/.*\(([0-9.]+) ms; reading the scene ([0-9.]+) ms, writing it ([0-9.]+) ms.*/\1 \2 \3/'
done | sort -n | sed -n 5p)
start_only=$(median "$bin" --version)
build_s=$(grep -Eo 'Finished .* in [0-9.]+m? ?[0-9.]*s' "$work/reproduce.log" | head -1 || true)
echo
echo "| measure (fresh clone of ${rev}, $(nproc) cores) | value |"
echo "| --- | --- |"
calc() { awk "BEGIN {printf \"$1\", $2}"; }
echo "| \`cargo xtask reproduce-paper\`, build included | $(calc %.0f "$t1 - $t0") s |"
echo "| then \`cargo test --workspace\` (reuses the build) | $(calc %.0f "$t2 - $t1") s |"
echo "| both, from nothing | $(calc %.1f "($t2 - $t0) / 60") min |"
echo "| the build's own report | ${build_s:-see $work/reproduce.log} |"
echo "| xtask binary | $(calc %.1f "$size / 1000000") MB |"
echo "| whole process: \`xtask --version\` (start-up alone), median of 10 | ${start_only} ms |"
echo "| whole process: \`xtask solve\` of the demo scene (56 free nodes), median of 10 | ${solve_demo} ms |"
echo "| whole process: \`xtask solve\` of the trivial model in extension (697 free nodes, cold), median of 10 | ${solve_trivial} ms |"
echo "| whole process: \`xtask solve\` of the full model at --element-scale 1.78 in extension (456 free nodes, cold), median of 10 | ${solve_456} ms (solve, read, write: ${parts_456} ms) |"
grep -E "^ +[a-z-]+: |every stage" "$work/reproduce.log" || true
