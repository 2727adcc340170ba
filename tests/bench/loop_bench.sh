#!/usr/bin/env bash
# Benchmark of the loop over DDS, against the in-process loop on the same scenario in the same run:
#   lockstep real-time factor of exo_sim + exo_controller (two processes), of the same with
#   exo_record (three), and of exo_scenario (one); medians of N repetitions and their ratios;
#   real time at 1 kHz: the simulator's and the controller's period jitter p50 / p99 / max and
#   overruns and ticks without a fresh input, under SCHED_FIFO where allowed and under the normal
#   scheduler, with the controller ticking on the sensor frames' arrival (its default) and on its
#   own clock (--free-running); and the age of the command the simulator applies each tick (its
#   sensor-to-command latency in ticks: 1 is the loop's own one-tick delay).
# Usage: loop_bench.sh BIN_DIR MODELS_DIR [REPETITIONS (default 5)] [REALTIME_S (default 5)]
# Build with the release preset for figures worth quoting (build/release/bin).
set -euo pipefail
bin=$1
models=$2
reps=${3:-5}
rt_s=${4:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scenario=$models/scenarios/forward_push_500n_impaired_exo_assist_falls.yaml
export EXO_DDS_DOMAIN=$((120 + ($$ + 17) % 90))

rtf_of_sim() { sed -n 's/.*s simulated in .* s (\([0-9.]*\)x real time).*/\1/p' "$1"; }
one=(); two=(); three=()
for i in $(seq "$reps"); do
  "$bin/exo_scenario" run "$scenario" --out "$tmp/in" > /dev/null || true
  one+=("$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["realtime_factor"])' "$tmp/in/summary.json")")

  "$bin/exo_controller" --hardware dds --scenario "$scenario" 2> /dev/null & ctl=$!
  "$bin/exo_sim" --scenario "$scenario" 2> "$tmp/sim2.err"; wait "$ctl"
  two+=("$(rtf_of_sim "$tmp/sim2.err")")

  "$bin/exo_record" --scenario "$scenario" --out "$tmp/rec" > /dev/null 2>&1 & rec=$!
  "$bin/exo_controller" --hardware dds --scenario "$scenario" 2> /dev/null & ctl=$!
  "$bin/exo_sim" --scenario "$scenario" --wait-recorder 2> "$tmp/sim3.err"; wait "$ctl"; wait "$rec" || true
  three+=("$(rtf_of_sim "$tmp/sim3.err")")
  echo "repetition $i: in-process ${one[-1]}x, sim + controller ${two[-1]}x, + recorder ${three[-1]}x" >&2
done

realtime() {  # realtime LABEL CONTROLLER_ARGS [--rt-priority P]
  local label=$1 ctl_args=$2; shift 2
  local d=$tmp/rt_$label
  "$bin/exo_record" --scenario "$scenario" --out "$d" --realtime > /dev/null 2>&1 & rec=$!
  # shellcheck disable=SC2086  # (the controller's own options, one word each)
  "$bin/exo_controller" --hardware dds --scenario "$scenario" --realtime --exit-with-sim $ctl_args "$@" 2> /dev/null & ctl=$!
  "$bin/exo_sim" --scenario "$scenario" --realtime --wait-recorder --wait-controller --duration-s "$rt_s" "$@" 2> /dev/null
  wait "$ctl" || true; wait "$rec" || true
  python3 - "$d" "$label" <<'PY'
import csv, sys
d, label = sys.argv[1], sys.argv[2]
for who in ("sim", "controller"):
    rows = [r for r in csv.DictReader(open("%s/timing_%s.csv" % (d, who))) if r["period_us"] != "0.00"]
    j = sorted(float(r["jitter_us"]) for r in rows)
    last = rows[-1]
    print("real time (%s) %-10s %5d ticks: jitter p50 %6.1f us, p99 %7.1f us, max %7.1f us; overruns %s; "
          "inputs missed %s, lost %s; watchdog trips %s" % (
              label, who, len(rows), j[len(j) // 2], j[int(0.99 * (len(j) - 1))], j[-1], last["overruns"],
              last["inputs_missed"], last["inputs_lost"], last["watchdog_trips"]))
# the sensor-to-command latency the simulator sees: the age in ticks of the command each tick used
# (1: the answer to the frame of the tick before, the loop's own one-tick delay)
ages = {}
for r in csv.DictReader(open("%s/timing_sim.csv" % d)):
    if r["period_us"] != "0.00" and int(r["input_tick"]) > 0:
        a = int(r["tick"]) - int(r["input_tick"])
        ages[min(a, 3)] = ages.get(min(a, 3), 0) + 1
n = sum(ages.values()) or 1
print("real time (%s) sim command age: %s" % (label, ", ".join(
    "%s %d (%.1f %%)" % ("%d tick%s" % (a, "" if a == 1 else "s") if a < 3 else ">= 3 ticks", c, 100.0 * c / n)
    for a, c in sorted(ages.items()))))
PY
}

python3 - "${one[*]}" "${two[*]}" "${three[*]}" <<'PY'
import statistics, sys
one, two, three = ([float(x) for x in a.split()] for a in sys.argv[1:4])
m1, m2, m3 = statistics.median(one), statistics.median(two), statistics.median(three)
print("lockstep, %d repetitions, median real-time factor (forward_push_500n_impaired_exo_assist_falls):" % len(one))
print("  in-process (exo_scenario)              %5.2fx" % m1)
print("  exo_sim + exo_controller               %5.2fx   ratio to in-process %.2f" % (m2, m2 / m1))
print("  exo_sim + exo_controller + exo_record  %5.2fx   ratio to in-process %.2f" % (m3, m3 / m1))
PY
# the controller on the sensor frames' arrival (the default) and on its own clock (--free-running)
if chrt -f 1 true 2> /dev/null; then
  realtime fifo "" --rt-priority 20
  realtime fifo_free_running --free-running --rt-priority 20
fi
realtime normal ""
realtime normal_free_running --free-running
