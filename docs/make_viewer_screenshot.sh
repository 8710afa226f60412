#!/usr/bin/env bash
# Regenerates the README's viewer screenshot (docs/viewer_impact.png): the main demo's hit
# (hit_default.toml) beside the same hit on iiwa14_pybullet, at the impact frame, in headless
# Chromium. Usage: bash docs/make_viewer_screenshot.sh [BUILD_DIR] [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-docs/viewer_impact.png}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$build/sim/hitflux-sim" hit --output "$scratch/iiwa7" > /dev/null
"$build/sim/hitflux-sim" hit --scenario sim/scenarios/hit_iiwa14_pybullet.toml \
  --output "$scratch/iiwa14" > /dev/null
"$build/sim/hitflux-sim" view "$scratch/iiwa7/hit.replay.json" "$scratch/iiwa14/hit.replay.json" \
  --output "$scratch/pair.html" > /dev/null
node "$build/viewer/screenshot.mjs" "$scratch/pair.html" "$out" --frame contact
echo "wrote $out"
