#!/usr/bin/env bash
# The main job: the closed loop as separate processes on DDS on this host (exo_sim, exo_controller,
# exo_record), in lockstep, and a report folder with the logs, summaries and plots of each run.
# Usage: scripts/run.sh [SCENARIO.yaml ...]
#        scripts/run.sh --hil JOINT_MAP.yaml [--real-drive] [SCENARIO.yaml ...]
#   default: the same 470 N push forward and to the right on a user of the paper's mean height and
#   mass with 0.8 of the reference strength, once with the exoskeleton in zero-torque mode (the
#   person steps and falls) and once with assistance (the person steps and recovers); over 200
#   seeds 76 and 96 of 200 runs recover, at a 4x smaller step 95 and 94 (docs/benchmarks.md,
#   "The exo's end stops": the difference is the step's). The report shows the torques person
#   and exo exchange.
#   --hil: bench HIL in real time: the joints of the joint map on CAN drives (exo_controller
#   --hardware mixed), emulated by exo_drive_emu unless --real-drive (then the drives on the map's
#   buses answer); default scenario: the 200 N forward push with assistance. The report adds the
#   candump log, drives.csv and drives.png.
# Environment: EXO_DDS_DOMAIN (default: one from this process's id), EXO_REPORTS (default
# reports/), EXO_BIN (a folder with the programs already built: no setup, no build), EXO_ANIMATE=0
# (no animation.mp4 and compare.mp4). Every process it starts is stopped when it ends, on Ctrl-C, or when one of them fails.
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cd "$(dirname "$0")/.."

hil=""
real_drive=0
while [ $# -gt 0 ]; do
  case "$1" in
    --hil) [ $# -ge 2 ] || { echo "run.sh: --hil needs a joint map (models/hil/*.yaml)" >&2; exit 2; }
           hil=$2; shift 2 ;;
    --real-drive) real_drive=1; shift ;;
    -*) echo "run.sh: unknown option $1 (usage: run.sh [--hil JOINT_MAP [--real-drive]] [SCENARIO ...])" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ -n "$hil" ] && [ ! -f "$hil" ]; then echo "run.sh: $hil: no such joint map" >&2; exit 2; fi
if [ "$real_drive" -eq 1 ] && [ -z "$hil" ]; then echo "run.sh: --real-drive is for --hil" >&2; exit 2; fi
scenarios=("$@")
if [ ${#scenarios[@]} -eq 0 ] && [ -n "$hil" ]; then
  scenarios=(models/scenarios/forward_push_200n_exo_assist.yaml)
elif [ ${#scenarios[@]} -eq 0 ]; then
  scenarios=(models/scenarios/forward_right_push_470n_weak_exo_zero_torque_falls.yaml
             models/scenarios/forward_right_push_470n_weak_exo_assist_recovers.yaml)
fi
for s in "${scenarios[@]}"; do
  [ -f "$s" ] || { echo "run.sh: $s: no such scenario file" >&2; exit 2; }
done

if [ -n "${EXO_BIN:-}" ]; then
  bin=$EXO_BIN  # programs already built (the test of this script)
else
  scripts/setup.sh
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
  echo "building (release) ..."
  cmake --preset release > /dev/null
  cmake --build --preset release -j2 --target exo_sim_app exo_controller_app exo_record exo_push \
    exo_drive_emu > /dev/null
  bin=build/release/bin
fi
emu=$bin/exo_drive_emu
# the real-time runs under SCHED_FIFO where this machine allows it
rt=()
if [ -n "$hil" ] && chrt -f 1 true 2> /dev/null; then rt=(--rt-priority 20); fi
export EXO_DDS_DOMAIN=${EXO_DDS_DOMAIN:-$((10 + $$ % 200))}
report="${EXO_REPORTS:-reports}/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$report"

pids=()
animations=()  # the runs' animations being made, in the background: each its own process group
stop_animations() {
  for p in "${animations[@]}"; do kill -- "-$p" 2> /dev/null || true; done
  animations=()
}
stop_all() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null || true; done
  pids=()
}
trap 'echo; echo "run.sh: interrupted; the logs so far are in $report" >&2; stop_all; stop_animations; exit 130' INT TERM
trap 'stop_all; stop_animations' EXIT

alive() { kill -0 "$1" 2> /dev/null; }

# one scenario through the three processes; prints its verdict line
run_one() {
  local scenario=$1 name out mode
  name=$(basename "$scenario" .yaml)
  out="$report/$name"
  mkdir -p "$out"
  mode=$(sed -n 's/^ *mode: *\([a-z_]*\).*/\1/p' "$scenario" | head -1)
  if [ -n "$hil" ] && [ "$mode" = "none" ]; then
    echo "  $name: exo.mode is none: no controller, nothing for --hil to drive" >&2
    return 1
  fi
  local drive=""
  if [ -n "$hil" ] && [ "$real_drive" -eq 0 ]; then
    # the emulated drives, above the loop's priority: a drive does not share the loop's CPUs
    "$emu" --joints "$hil" ${rt:+--rt-priority 30} --log "$out/can_drive.log" 2> "$out/exo_drive_emu.log" &
    drive=$!; pids+=("$drive")
  fi
  local timing=() ctl_hw=(--hardware dds)
  if [ -n "$hil" ]; then
    timing=(--realtime "${rt[@]}")
    ctl_hw=(--hardware mixed --joints "$hil" --exit-with-sim --can-log "$out/can.log")
  fi
  "$bin/exo_record" --scenario "$scenario" --out "$out" ${hil:+--realtime} > "$out/verdict.txt" 2> "$out/exo_record.log" &
  local rec=$!; pids+=("$rec")
  local ctl=""
  if [ "$mode" != "none" ]; then
    "$bin/exo_controller" "${ctl_hw[@]}" --scenario "$scenario" "${timing[@]}" 2> "$out/exo_controller.log" &
    ctl=$!; pids+=("$ctl")
  fi
  local wait_ctl=()
  [ -n "$hil" ] && wait_ctl=(--wait-controller)
  "$bin/exo_sim" --scenario "$scenario" --wait-recorder "${wait_ctl[@]}" "${timing[@]}" --progress 2> "$out/exo_sim.log" &
  local sim=$!; pids+=("$sim")
  # progress, and a stop as soon as one process fails
  while alive "$sim"; do
    if ! alive "$rec" || { [ -n "$ctl" ] && ! alive "$ctl"; }; then
      sleep 0.5
      if alive "$sim"; then
        echo >&2
        echo "run.sh: $name: a process stopped early; see $out/*.log" >&2
        stop_all
        return 1
      fi
    fi
    [ -t 2 ] && printf '\r  %-50s %s' "$name" "$(tr '\r' '\n' < "$out/exo_sim.log" | grep 'simulated' | tail -1 | sed 's/exo_sim: //')" >&2
    sleep 0.5
  done
  local rc=0
  wait "$sim" || rc=$?
  [ -n "$ctl" ] && { wait "$ctl" || true; }
  wait "$rec" || true
  [ -n "$drive" ] && { kill "$drive" 2> /dev/null || true; wait "$drive" 2> /dev/null || true; }
  pids=()
  [ -t 2 ] && printf '\r%-80s\r' "" >&2
  if [ "$rc" -ne 0 ]; then
    echo "  $name: exo_sim failed (exit $rc): $(tail -1 "$out/exo_sim.log")"
    return 1
  fi
  # the verdict, from the summary
  python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
peak = max(v["torque_nm"] for v in s["peak_interaction"].values()) if s["peak_interaction"] else 0.0
print("  %-50s %-11s %-16s %d steps, peak cuff torque %5.1f Nm, human effort %6.0f Nm s; criteria %s" % (
    s["scenario"], s["exo_mode"], ("FELL at %.2f s" % s["fall_time_s"]) if s["fell"] else "recovered",
    len(s["steps"]), peak, s["human_effort_nm_s"], "pass" if s["passed"] else "FAIL"))
PY
  # bench HIL: how each drive ended the run
  if [ -n "$hil" ]; then
    sed -n 's/^exo_controller: \([a-z_]*\) (bus \(.*\)): \([a-z]*.*\), [0-9]* boot-ups seen$/    drive \1 (bus \2): \3/p' \
      "$out/exo_controller.log"
  fi
  return 0
}

if [ -n "$hil" ]; then
  echo "bench HIL ($hil$([ "$real_drive" -eq 1 ] && echo ", real drives" || echo ", drives emulated by exo_drive_emu")): exo_sim + exo_controller --hardware mixed + exo_record on DDS domain $EXO_DDS_DOMAIN, real time; report in $report"
else
  echo "exo_sim + exo_controller + exo_record on DDS domain $EXO_DDS_DOMAIN, lockstep; report in $report"
fi
runs=()
failed=0
# each run's animation is made as soon as it ends, beside the next run (a lockstep loop keeps
# about one core busy) and the plots, at a lower priority; in real time (--hil) only after the runs
animate=0
if [ "${EXO_ANIMATE:-1}" = 0 ]; then
  :
elif command -v ffmpeg > /dev/null && /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
  animate=1
else
  echo "run.sh: no ffmpeg or matplotlib for /usr/bin/python3 (scripts/setup.sh installs them): no animations" >&2
fi
# in the background, a process group of its own (stopped whole on Ctrl-C): animate_run.py ARGS
animate_bg() {
  setsid nice -n 10 /usr/bin/python3 scripts/animate_run.py "$@" 2>> "$report/animate_run.log" &
  animations+=($!)
}
# the last run's: its animation, then, once the earlier ones have ended, the runs side by side
# (args: N, the earlier animations' pids, the last run, every run)
last_job='
  n=$1; shift; earlier=("${@:1:n}"); shift "$n"; last=$1; shift
  /usr/bin/python3 scripts/animate_run.py --no-compare "$last" || exit 1
  [ $# -ge 2 ] || exit 0
  for _ in $(seq 1500); do
    alive=0
    for p in "${earlier[@]}"; do kill -0 "$p" 2> /dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.2
  done
  for r in "$@"; do
    [ -f "$r/animation.mp4" ] || { echo "animate_run: $r: no animation.mp4, so no compare.mp4" >&2; exit 1; }
  done
  exec /usr/bin/python3 scripts/animate_run.py --compare-only "$@"'
last_animated=0
n_done=0
for s in "${scenarios[@]}"; do
  n_done=$((n_done + 1))
  if run_one "$s"; then
    runs+=("$report/$(basename "$s" .yaml)")
    if [ $animate -eq 1 ] && [ -z "$hil" ]; then
      if [ "$n_done" -lt ${#scenarios[@]} ]; then
        animate_bg --no-compare "${runs[-1]}"
      else
        setsid nice -n 10 bash -c "$last_job" run.sh ${#animations[@]} "${animations[@]}" "${runs[-1]}" \
          "${runs[@]}" 2>> "$report/animate_run.log" &
        animations+=($!)
        last_animated=1
      fi
    fi
  else
    failed=1
  fi
done
if [ ${#runs[@]} -gt 0 ]; then
  if /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
    /usr/bin/python3 scripts/plot_report.py "${runs[@]}" || echo "run.sh: the plots failed" >&2
  else
    echo "run.sh: no matplotlib for /usr/bin/python3 (scripts/setup.sh installs it): no plots" >&2
  fi
  # the animations (side and front views), and the runs side by side in sync at the push
  if [ $animate -eq 1 ]; then
    ok=1
    [ -z "$hil" ] || animate_bg "${runs[@]}"  # real time: only now, the runs are over
    for p in "${animations[@]}"; do wait "$p" || ok=0; done
    animations=()
    # the last scenario failed: the others side by side now
    if [ -z "$hil" ] && [ $last_animated -eq 0 ] && [ ${#runs[@]} -gt 1 ] && [ $ok -eq 1 ]; then
      animate_bg --compare-only "${runs[@]}"
      wait "${animations[0]}" || ok=0
      animations=()
    fi
    [ $ok -eq 1 ] || echo "run.sh: the animations failed (see $report/animate_run.log)" >&2
  fi
fi
echo "report: $report"
echo "  per run: summary.json, CSV logs, top_view.png, joint_angles.png, exo_torques.png, interaction.png, animation.mp4"
[ -n "$hil" ] && echo "  bench HIL: drives.csv, drives.png, can.log (candump log of the controller's buses)"
[ ${#runs[@]} -gt 1 ] && echo "  compare.png, compare.mp4: the runs side by side"
exit $failed
