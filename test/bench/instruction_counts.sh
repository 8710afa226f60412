#!/usr/bin/env bash
# Instructions per call of the iiwa7 model-layer quantities under callgrind
# (repeatable, unlike wall time on a shared machine): runs each quantity for
# 2,000 and 12,000 calls and divides the difference by 10,000, which cancels
# start-up and configuration sampling. Then the spread of one controller cycle
# over 1,000 states, per mode (min, median, max, max/min of the per-state counts).
#   test/bench/instruction_counts.sh [build-dir]
set -euo pipefail
build="${1:-build}"
exe="$build/test/bench/hitflux-instruction-counts"
command -v valgrind > /dev/null || { echo "valgrind is needed (apt-get install valgrind)"; exit 1; }
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" "$1" "$2" 2>&1 |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
declare -A per_call
printf "%-14s %14s\n" quantity "instr/call"
for q in jacobian_mass mass lambda lambda6 gradient gradient6 gradient_fd directional stein step_ik \
  step_qp step_qp_cold step_ik_loop step_qp_loop; do
  a=$(count "$q" 2000)
  b=$(count "$q" 12000)
  per_call[$q]=$(( (b - a) / 10000 ))
  printf "%-14s %14d\n" "$q" "${per_call[$q]}"
done
awk -v fd="${per_call[gradient_fd]}" -v an="${per_call[gradient]}" \
  'BEGIN { printf "FD (Algorithm 1, generated) / analytic gradient: %.2f\n", fd / an }'

# One controller cycle (HittingController<iiwa7>::step) per state over 1,000 states (random
# configurations within the joint limits, configurations near the hit's q_m, closed-loop hitting
# runs; hitflux-cycle-spread documents the set): each step is counted on its own.
spread="$build/test/bench/hitflux-cycle-spread"
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
printf "\n%-11s %8s %8s %8s %8s  (instructions per controller cycle over 1,000 states)\n" \
  mode min median max max/min
for mode in ik increasing specific qp baseline; do
  valgrind --tool=callgrind --collect-atstart=no --combine-dumps=yes --callgrind-out-file="$out" \
    "$spread" "$mode" 1000 > /dev/null 2>&1
  # One dump per state; the last one is the empty dump at exit.
  sed -n 's/^totals: \([0-9]*\)$/\1/p' "$out" | awk 'NR <= 1000' | sort -n |
    awk -v mode="$mode" '{ c[NR] = $1 }
      END { if (NR != 1000) { print mode ": expected 1000 counts, got " NR; exit 1 }
            printf "%-11s %8d %8d %8d %8.3f\n", mode, c[1], (c[500] + c[501]) / 2, c[NR], c[NR] / c[1] }'
done
