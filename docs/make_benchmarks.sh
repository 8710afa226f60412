#!/usr/bin/env bash
# Runs the benchmark programs of a Release build and writes their tables as Markdown, headed by the
# machine and the commit they were measured on (docs/benchmarks.md explains each table).
#   bash docs/make_benchmarks.sh BUILD_DIR [OUT.md]      (default docs/benchmark-tables.md; - for stdout)
# Takes about two and a half minutes on a 2-core machine; the instruction counts need valgrind.
set -euo pipefail
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: bash docs/make_benchmarks.sh BUILD_DIR [OUT.md]" >&2
  exit 2
fi
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "$1" && pwd)"
out="${2:-$repo/docs/benchmark-tables.md}"
[ "$out" = "-" ] && out=/dev/stdout
bench="$build/test/bench"
for exe in hitflux-bench-model hitflux-bench-controller hitflux-bench-planner \
  hitflux-instruction-counts hitflux-cycle-spread; do
  [ -x "$bench/$exe" ] || { echo "missing $bench/$exe: build the benchmarks first" >&2; exit 1; }
done

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
compiler="$(cache_value CMAKE_CXX_COMPILER)"
build_type="$(cache_value CMAKE_BUILD_TYPE)"
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)"
commit="$(git -C "$repo" rev-parse --short HEAD)"
git -C "$repo" diff --quiet HEAD -- || commit="$commit (with uncommitted changes)"
status=0
load_before="$(cut -d ' ' -f 1-3 /proc/loadavg)"

echo "running hitflux-bench-model" >&2
"$bench/hitflux-bench-model" > "$scratch/model.txt"
echo "running hitflux-bench-controller" >&2
"$bench/hitflux-bench-controller" > "$scratch/controller.txt"
echo "running hitflux-bench-planner" >&2
"$bench/hitflux-bench-planner" > "$scratch/planner.txt"
if command -v valgrind > /dev/null; then
  echo "running test/bench/instruction_counts.sh" >&2
  if ! bash "$repo/test/bench/instruction_counts.sh" "$build" > "$scratch/instructions.txt" 2>&1; then
    echo "instruction_counts.sh failed: the table above is incomplete" >> "$scratch/instructions.txt"
    status=1
  fi
else
  echo "valgrind not found (apt-get install valgrind): instruction counts not measured" \
    > "$scratch/instructions.txt"
fi

# The summary each program prints after Google Benchmark's own table starts at this line.
summary() { awk -v start="$2" 'index($0, start) == 1 { on = 1 } on' "$1"; }
raw() { awk -v start="$2" 'index($0, start) == 1 { exit } { print }' "$1"; }

{
  echo "# hitflux benchmark tables"
  echo
  echo "Written by \`docs/make_benchmarks.sh\` from one run."
  echo
  echo "| | |"
  echo "|---|---|"
  echo "| commit | $commit |"
  echo "| CPU | $cpu |"
  echo "| cores | $(nproc) |"
  echo "| kernel | $(uname -sr) |"
  echo "| compiler | $("$compiler" --version | head -n 1) |"
  echo "| build type | ${build_type:-none} |"
  echo "| load average before the run (1, 5, 15 min) | $load_before |"
  echo
  echo "## Model layer (\`hitflux-bench-model\`)"
  echo
  echo "Median wall time per call over 1,000 random iiwa7 configurations, hitflux against orocos-KDL."
  echo
  echo '```'
  summary "$scratch/model.txt" "hitflux model layer"
  echo '```'
  echo
  echo "## Controller step (\`hitflux-bench-controller\`)"
  echo
  echo "Each call timed on its own: p50, p99, p99.9 and max per mode; inertia-QP iterations; the"
  echo "inertia-QP step against the same step on KDL dynamics with a finite-difference Stein gradient."
  echo
  echo '```'
  summary "$scratch/controller.txt" "hitflux controller, iiwa7"
  echo '```'
  echo
  echo "## Feasibility queries (\`hitflux-bench-planner\`)"
  echo
  echo "plan_feasibility (100 seeds) at the 16 hit points of Fig. 8c on both robots: wall time and"
  echo "the largest flux, the flux ascent on the analytic gradient beside forward differences."
  echo
  tail -n +3 "$scratch/planner.txt"
  echo
  echo "## Instructions per call (\`test/bench/instruction_counts.sh\`, callgrind)"
  echo
  echo '```'
  cat "$scratch/instructions.txt"
  echo '```'
  echo
  echo "<details><summary>Google Benchmark output</summary>"
  echo
  echo '```'
  raw "$scratch/model.txt" "hitflux model layer"
  raw "$scratch/controller.txt" "hitflux controller, iiwa7"
  echo '```'
  echo
  echo "</details>"
} > "$out"
echo "wrote $out" >&2
exit "$status"
