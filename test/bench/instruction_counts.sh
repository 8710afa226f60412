#!/usr/bin/env bash
# Instructions per call of the iiwa7 model-layer quantities under callgrind
# (repeatable, unlike wall time on a shared machine): runs each quantity for
# 2,000 and 12,000 calls and divides the difference by 10,000, which cancels
# start-up and configuration sampling. Then the spread and worst case of one
# controller cycle per mode over random, near-q_m, closed-loop and fuzz-corpus
# states, checked against the documented worst case (exit status 1 above it).
#   test/bench/instruction_counts.sh [build-dir]
set -euo pipefail
build="${1:-build}"
exe="$build/test/bench/hitflux-instruction-counts"
command -v valgrind > /dev/null || { echo "valgrind is needed (apt-get install valgrind)"; exit 1; }
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" "$1" "$2" 2>&1 |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
dumps="$(mktemp -d)"
trap 'rm -rf "$dumps"' EXIT
declare -A per_call
printf "%-14s %14s\n" quantity "instr/call"
for q in jacobian_mass mass lambda lambda6 gradient gradient6 gradient_fd directional mass_gradient \
  stein step_ik \
  step_qp step_qp_cold step_ik_loop step_qp_loop; do
  # The two runs of a quantity side by side (the counts do not depend on what else runs).
  count "$q" 2000 > "$dumps/$q.short" &
  count "$q" 12000 > "$dumps/$q.long" &
  wait
  a=$(cat "$dumps/$q.short")
  b=$(cat "$dumps/$q.long")
  per_call[$q]=$(( (b - a) / 10000 ))
  printf "%-14s %14d\n" "$q" "${per_call[$q]}"
done
awk -v fd="${per_call[gradient_fd]}" -v an="${per_call[gradient]}" \
  'BEGIN { printf "FD (Algorithm 1, generated) / analytic gradient: %.2f\n", fd / an }'

# One controller cycle (HittingController<iiwa7>::step) per state, each step counted on its own:
# 1,000 random configurations within the joint limits, 100 near the hit's q_m, 1,000 along
# closed-loop hitting runs, and every state of the iiwa7 inputs of the fuzz_controller corpus and
# regressions (1,018 today), hostile ones included (hitflux-cycle-spread documents the sets). Per
# mode: min, median, max and max/min over the steps that gave a command (ok or degraded), the set
# of that max, and the max over the steps that failed (their early exits are the minima). The
# run fails when either max exceeds the mode's documented worst case (docs/benchmarks.md) by
# more than the margin. Each mode runs three times: as configured by default, with limit_motion
# on, and with a flat striker's face task (face_axis).
spread="$build/test/bench/hitflux-cycle-spread"
# MODE+limits: the same with limit_motion on (the joint acceleration and jerk shaping);
# MODE+face: with the face task.
runs="ik increasing specific qp baseline ik+limits increasing+limits specific+limits qp+limits
  baseline+limits ik+face increasing+face specific+face qp+face baseline+face"
declare -A worst=([ik]=7711 [increasing]=8954 [specific]=8952 [qp]=20353 [baseline]=7729
  [ik+limits]=10659 [increasing+limits]=13092 [specific+limits]=12964 [qp+limits]=21939
  [baseline+limits]=11580 [ik+face]=17079 [increasing+face]=18354 [specific+face]=18355
  [qp+face]=34619 [baseline+face]=17129)
margin_percent=10
# Two runs at a time (the counts do not depend on what else runs).
printf '%s\n' $runs |
  xargs -P 2 -I RUN sh -c 'mode="${3%%+*}"; options=""
    case "$3" in *+limits*) options="$options --limit-motion" ;; esac
    case "$3" in *+face*) options="$options --face" ;; esac
    valgrind --tool=callgrind --collect-atstart=no --combine-dumps=yes \
    --callgrind-out-file="$1/$3" --log-file="$1/$3.log" "$2" "$mode" $options > "$1/$3.out"' sh \
    "$dumps" "$spread" RUN
printf "\n%-17s %8s %8s %8s %8s  %-12s %11s  (instructions per controller cycle)\n" \
  mode min median max max/min "max from" "failed max"
failed=0
for mode in $runs; do
  out="$dumps/$mode"
  states="$(sed -n 's/^[a-z+]*: \([0-9]*\) states counted.*/\1/p' "$out.out")"
  # One dump per state, named SET:command or SET:failed; the last one is the empty dump at exit.
  sed -n -e 's/^desc: Trigger: Client Request: \(.*\)$/\1/p' -e 's/^desc: Trigger: Program .*/exit/p' \
    -e 's/^totals: \([0-9]*\)$/\1/p' "$out" | paste - - | awk '$1 != "exit"' | sort -k2,2n |
    awk -v mode="$mode" -v states="$states" -v worst="${worst[$mode]}" -v margin="$margin_percent" '
      { split($1, name, ":") }
      name[2] == "command" { n++; set[n] = name[1]; c[n] = $2 }
      name[2] == "failed" { nf++; if ($2 > failed_max) failed_max = $2 }
      END {
        if (states < 3000 || n + nf != states) {
          print mode ": expected " states " counts (at least 3000), got " n + nf
          exit 1
        }
        median = n % 2 ? c[(n + 1) / 2] : (c[n / 2] + c[n / 2 + 1]) / 2
        printf "%-17s %8d %8d %8d %8.3f  %-12s %11d\n", mode, c[1], median, c[n], c[n] / c[1],
          set[n], failed_max
        bound = int(worst * (100 + margin) / 100)
        top = c[n] > failed_max ? c[n] : failed_max
        if (top > bound) {
          printf "%s: a step took %d instructions, above the bound %d (documented worst case %d + %d %%)\n",
            mode, top, bound, worst, margin
          exit 1
        }
      }' || failed=1
done
printf "bound per mode: its documented worst case + %d %% (docs/benchmarks.md)\n" "$margin_percent"
for mode in $runs; do cat "$dumps/$mode.out"; done
exit "$failed"
