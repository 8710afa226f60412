#!/usr/bin/env bash
# Instructions per call of the iiwa7 model-layer quantities under callgrind
# (repeatable, unlike wall time on a shared machine): runs each quantity for
# 2,000 and 12,000 calls and divides the difference by 10,000, which cancels
# start-up and configuration sampling.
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
