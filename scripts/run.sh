#!/usr/bin/env bash
# The main job. Builds exohil, plans the recovery step of the paper's mean subject after a push
# (once per weight preset of the paper, w1, w2, w3), then runs the push scenarios in the
# in-process closed loop (zero torque and assist) and writes a report folder.
# Usage: scripts/run.sh [VX,VY]   (CoM velocity after the push for the planner, m/s; default 0.5,0)
set -euo pipefail
cd "$(dirname "$0")/.."
velocity=${1:-0.5,0}

scripts/setup.sh
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
cmake --preset release > /dev/null
cmake --build --preset release --target exo_plan exo_scenario > /dev/null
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
report="reports/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$report"
echo "closed loop in one process (human + exo + controller), report in $report:"
for scenario in forward_push_200n_exo_zero_torque_detects forward_push_200n_exo_assist; do
  build/release/sim/exo_scenario run "models/scenarios/$scenario.yaml" --out "$report/$scenario" || true
done
echo "report: $report (summary.json and CSV logs per run)"
