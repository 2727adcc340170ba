#!/usr/bin/env bash
# The main job. For now: builds exohil and plans the recovery step of the paper's mean subject
# after a forward push, once per weight preset of the paper (w1, w2, w3), then answers the
# example problems of models/examples/plan_problems.jsonl.
# Usage: scripts/run.sh [VX,VY]   (CoM velocity after the push, m/s; default 0.5,0)
set -euo pipefail
cd "$(dirname "$0")/.."
velocity=${1:-0.5,0}

scripts/setup.sh
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
cmake --preset release > /dev/null
cmake --build --preset release --target exo_plan > /dev/null
plan=build/release/controller/exo_plan

echo "planned recovery step after a push to a CoM velocity of ${velocity} m/s (models/controller.yaml):"
printf '%-4s %-6s %-18s %-10s %-12s %s\n' preset leg "cop_T [m]" "T [s]" "length [m]" "DCM offset [m]"
for preset in w1 w2 w3; do
  "$plan" --preset "$preset" --push-velocity "$velocity" | python3 -c '
import json, sys
q = json.load(sys.stdin)
print("%-4s %-6s [%6.3f, %6.3f]   %-10.3f %-12.3f [%6.3f, %6.3f]  %s" % (q["preset"], q["swing_leg"],
      q["cop_T"][0], q["cop_T"][1], q["duration_s"], q["step_length_m"], q["gamma_T"][0], q["gamma_T"][1],
      ",".join(q["active_bounds"]) or "no bound active"))'
done
echo
echo "models/examples/plan_problems.jsonl through exo_plan:"
"$plan" --input models/examples/plan_problems.jsonl
