#!/usr/bin/env bash
# Cold solves across the models' range, for comparing solver changes by what they cost:
# both models in the study's three postures at 2.9 and 1 N on every muscle, with elements of
# the model's length and 1.78 times it (24 scenes), two mixed loadings, and 40 postures and
# muscle forces drawn once at random (fixed here, so every run solves the same 66 scenes).
# Each is solved by `xtask solve` from the scene's own (draped) positions.
#
#   scripts/cold-solves.sh [XTASK]      # XTASK defaults to target/debug/xtask
#
# Prints one line per scene (name, Newton iterations, solve time in ms as `xtask solve`
# reports it) and the totals; a scene that does not converge is listed as FAILED and makes
# the exit status non-zero, and a scene that `xtask scene` refuses ends the run with its
# error on stderr and a total marked INCOMPLETE. Iteration counts do not depend on the
# machine; times do (compare two builds by alternating them). Leaves nothing behind.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
xtask="${1:-$repo/target/debug/xtask}"
work="$(mktemp -d /tmp/extensor-cold-solves.XXXXXX)"
trap 'rm -rf "$work"' EXIT
specs=()
for model in full trivial; do
  for posture in extension mid-flexion flexion; do
    for load in 2.9 1; do
      for scale in 1 1.78; do
        specs+=("$model $posture EDC=$load,UI=$load,RI=$load,LU=$load $scale")
      done
    done
  done
done
specs+=(
  "full 30,60,20 EDC=5,UI=1,RI=2,LU=0.5 1"
  "full 80,20,40 EDC=1,UI=4,RI=4,LU=2 1"
  "trivial 9,50,6 EDC=0.62,UI=3.31,RI=2.32,LU=0.54 1"
  "full 1,55,53 EDC=0.61,UI=0.73,RI=2.66,LU=5.00 1"
  "full 70,80,74 EDC=5.70,UI=3.55,RI=2.50,LU=5.86 1"
  "full 27,53,18 EDC=3.34,UI=3.51,RI=3.45,LU=4.16 1"
  "full 37,12,70 EDC=4.33,UI=3.47,RI=3.79,LU=3.08 1.78"
  "trivial 49,74,58 EDC=2.30,UI=1.64,RI=1.24,LU=4.72 1"
  "trivial 57,63,43 EDC=4.43,UI=1.87,RI=5.89,LU=0.88 1.78"
  "full 86,43,19 EDC=5.61,UI=2.65,RI=5.78,LU=0.65 1.78"
  "trivial 78,44,76 EDC=3.08,UI=4.82,RI=0.60,LU=0.74 1.78"
  "trivial 79,85,8 EDC=0.55,UI=4.27,RI=3.95,LU=5.96 1.78"
  "trivial 81,49,44 EDC=0.33,UI=2.88,RI=1.17,LU=0.88 1"
  "full 88,36,16 EDC=4.48,UI=2.51,RI=5.52,LU=3.08 1"
  "trivial 41,70,35 EDC=5.32,UI=4.95,RI=5.21,LU=1.81 1.78"
  "trivial 77,48,29 EDC=1.08,UI=1.22,RI=1.55,LU=1.55 1.78"
  "full 23,36,0 EDC=1.04,UI=3.30,RI=3.74,LU=2.05 1"
  "full 48,99,71 EDC=2.48,UI=2.51,RI=0.80,LU=3.88 1"
  "full -2,26,56 EDC=1.14,UI=2.17,RI=0.50,LU=0.20 1"
  "full 36,78,3 EDC=0.61,UI=1.41,RI=2.38,LU=3.88 1.78"
  "trivial 50,15,14 EDC=5.12,UI=5.96,RI=2.90,LU=3.01 1"
  "full 3,95,43 EDC=4.49,UI=2.98,RI=4.21,LU=3.19 1"
  "trivial 8,88,69 EDC=5.50,UI=4.60,RI=1.93,LU=3.93 1"
  "trivial 56,46,21 EDC=2.26,UI=1.49,RI=3.34,LU=3.12 1"
  "full 20,51,29 EDC=1.36,UI=3.06,RI=4.44,LU=5.94 1.78"
  "trivial 23,24,77 EDC=5.75,UI=2.79,RI=5.63,LU=5.93 1.78"
  "full 18,13,29 EDC=2.93,UI=2.16,RI=3.00,LU=5.91 1"
  "trivial 73,44,10 EDC=5.04,UI=0.90,RI=2.45,LU=4.33 1"
  "trivial 12,55,42 EDC=0.70,UI=5.69,RI=4.39,LU=2.89 1"
  "full 11,16,3 EDC=1.08,UI=5.45,RI=4.88,LU=1.05 1.78"
  "trivial 9,70,70 EDC=0.96,UI=0.28,RI=5.83,LU=3.97 1"
  "trivial 14,27,3 EDC=1.66,UI=1.90,RI=1.60,LU=3.60 1.78"
  "trivial 6,7,45 EDC=5.41,UI=4.04,RI=4.93,LU=3.20 1"
  "full 57,65,2 EDC=5.26,UI=4.70,RI=3.73,LU=4.70 1"
  "full 8,60,79 EDC=4.41,UI=3.43,RI=2.09,LU=3.21 1.78"
  "full 61,7,31 EDC=1.31,UI=0.44,RI=0.77,LU=2.82 1"
  "full 46,41,78 EDC=5.85,UI=3.72,RI=1.36,LU=1.81 1.78"
  "full 79,66,33 EDC=5.55,UI=5.38,RI=1.38,LU=2.80 1.78"
  "full 40,56,40 EDC=0.62,UI=1.60,RI=0.62,LU=4.08 1"
  "full 81,82,46 EDC=1.03,UI=5.32,RI=5.81,LU=1.47 1"
  "trivial 52,20,28 EDC=1.14,UI=2.70,RI=3.19,LU=2.17 1"
  "trivial 30,11,46 EDC=0.31,UI=3.41,RI=2.75,LU=0.30 1.78"
)
i=0
for spec in "${specs[@]}"; do
  read -r model posture muscles scale <<< "$spec"
  name=$(printf "%02d-%s-%s-%s" "$i" "$model" "$posture" "$scale")
  i=$((i + 1))
  if ! err=$("$xtask" scene --model "$model" --posture "$posture" --muscles "$muscles" \
    --element-scale "$scale" --out "$work/scene.json" 2>&1); then
    echo "$name: $err" >&2
    echo "$name STOPPED"
    exit 1
  fi
  line=$("$xtask" solve "$work/scene.json" --out "$work/solved.json" 2>&1 | tail -n 1) || true
  if [[ $line =~ converged\ in\ ([0-9]+)\ iterations\ \(([0-9.]+)\ ms ]]; then
    echo "$name ${BASH_REMATCH[1]} ${BASH_REMATCH[2]}"
  else
    echo "$name FAILED: $line"
  fi
done | awk '
  $2 == "FAILED:" { failed++; n++; print; next }
  $2 == "STOPPED" { stopped = $1; next }
  { printf "%-36s %5d %8.1f\n", $1, $2, $3; it += $2; ms += $3; n++ }
  END {
    if (stopped != "") {
      printf "%-36s %5d %8.1f   (INCOMPLETE: %d scenes, stopped at %s)\n", "total", it, ms, n, stopped
      exit 1
    }
    if (n == 0) exit 1
    printf "%-36s %5d %8.1f   (%d scenes, %d failed)\n", "total", it, ms, n, failed
    exit failed > 0
  }'
