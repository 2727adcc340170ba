#!/usr/bin/env bash
# The paper's experiments in simulation (issue 7): each NAME runs its sweep (resumed if it was
# interrupted) and writes a report folder with PNG figures, the CSV of the numbers behind them and
# findings.md.
# Usage: scripts/reproduce.sh [-j N] [--out DIR] NAME...
#   weights      models/sweeps/paper_weights.yaml      -> DIR/weights/      (Fig. optWeights)
#   zero_torque  models/sweeps/paper_zero_torque.yaml  -> DIR/zero_torque/  (Fig. experimentCond)
#   assist       models/sweeps/paper_assist.yaml       -> DIR/assist/       (Figs. jointTrajectories-
#                                                         ZTandK04, desiredTorquesRightK04)
#   interaction  models/sweeps/paper_assist.yaml       -> DIR/interaction/  (cuff torques, effort)
#   capture      models/sweeps/capture_map.yaml        -> DIR/capture/      (capturability maps)
#   human        models/sweeps/human_quiet.yaml and    -> DIR/human/        (the virtual human's
#                human_pushes.yaml                                          yardsticks Y1-Y9)
#   grid         models/sweeps/human_grid.yaml and     -> DIR/grid/         (push grids: monotone
#                human_grid_no_sway.yaml                                    and mirrored outcomes)
#   all          every one of them (the grids are the longest: 3600 runs of 8 s)
# DIR defaults to reports/paper (EXO_REPORTS/paper); the sweeps' runs go to DIR/sweeps/. -j
# defaults to the number of CPUs. EXO_BIN: a folder with exo_scenario already built (no build).
set -euo pipefail

usage() { echo "usage: scripts/reproduce.sh [-j N] [--out DIR] weights|zero_torque|assist|interaction|capture|human|grid|all ..." >&2; exit 2; }
jobs=$(nproc)
root=$(cd "$(dirname "$0")/.." && pwd)
out="${EXO_REPORTS:-$root/reports}/paper"
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    -j) [ $# -ge 2 ] || usage; jobs=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || usage; out=$2; shift 2 ;;
    weights|zero_torque|assist|interaction|capture|human|grid) names+=("$1"); shift ;;
    all) names+=(weights zero_torque assist interaction capture human grid); shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "reproduce.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[ ${#names[@]} -gt 0 ] || usage
case "$jobs" in ''|*[!0-9]*|0) echo "reproduce.sh: -j needs a positive number, not '$jobs'" >&2; exit 2 ;; esac
# the caller's relative paths, before going to the repository
out=$(realpath -m "$out")
[ -n "${EXO_BIN:-}" ] && EXO_BIN=$(realpath -m "$EXO_BIN")
cd "$root"

if [ -n "${EXO_BIN:-}" ]; then
  bin=$EXO_BIN
else
  scripts/setup.sh
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
  echo "building exo_scenario (release) ..."
  cmake --preset release > /dev/null
  cmake --build --preset release -j2 --target exo_scenario > /dev/null
  bin=build/release/bin
fi
mkdir -p "$out/sweeps"

for name in "${names[@]}"; do
  echo "== $name -> $out/$name"
  if [ "$name" = human ]; then
    "$bin/exo_scenario" sweep models/sweeps/human_quiet.yaml --out "$out/sweeps/human_quiet" -j "$jobs"
    "$bin/exo_scenario" sweep models/sweeps/human_pushes.yaml --out "$out/sweeps/human_pushes" -j "$jobs"
    rm -rf "${out:?}/human"
    /usr/bin/python3 scripts/plot_human.py "$out/sweeps/human_quiet" "$out/sweeps/human_pushes" "$out/human"
    continue
  fi
  if [ "$name" = grid ]; then
    "$bin/exo_scenario" sweep models/sweeps/human_grid.yaml --out "$out/sweeps/human_grid" -j "$jobs"
    "$bin/exo_scenario" sweep models/sweeps/human_grid_no_sway.yaml --out "$out/sweeps/human_grid_no_sway" -j "$jobs"
    rm -rf "${out:?}/grid"
    /usr/bin/python3 scripts/plot_grid.py "$out/sweeps/human_grid" "$out/sweeps/human_grid_no_sway" "$out/grid"
    continue
  fi
  if [ "$name" = capture ]; then
    "$bin/exo_scenario" capture models/sweeps/capture_map.yaml --out "$out/capture" -j "$jobs"
    /usr/bin/python3 scripts/plot_capture.py "$out/capture"
    continue
  fi
  spec=$name
  [ "$name" = interaction ] && spec=assist
  "$bin/exo_scenario" sweep "models/sweeps/paper_$spec.yaml" --out "$out/sweeps/$spec" -j "$jobs"
  rm -rf "${out:?}/$name"  # the report as this call makes it, nothing left from an earlier one
  /usr/bin/python3 scripts/plot_paper.py "$name" "$out/sweeps/$spec" "$out/$name"
done
echo "reproduce.sh: reports in $out: ${names[*]}"
