#!/usr/bin/env bash
# The loop as separate processes on DDS (exo_sim, exo_controller, exo_record, exo_push) over
# loopback, each case on a DDS domain of its own:
#   lockstep: byte-identical logs to exo_scenario's in-process run, also with 1 % of the commands
#   dropped on the way (sent again); a controller that dies stops the run with exit 3 and the
#   logs stay; no controller: a clear message.
#   real time: kill -9 of the controller -> zero torque within 3 ticks (from the logs); controller
#   started before the simulator; a restarted controller resumes without a torque jump; dropped
#   and reordered commands are counted and never applied out of order; a push from exo_push
#   reaches the simulator.
#   bad input exits 2 with a message.
# Usage: dds_loop_test.sh BIN_DIR MODELS_DIR   (BIN_DIR holds exo_sim, exo_controller, ...)
set -euo pipefail
bin=$1
models=$2
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*/*.err; do [ -f "$f" ] && { echo "--- $f" >&2; tail -5 "$f" >&2; }; done
  exit 1
}
domain=$((120 + $$ % 90))
next_domain() { domain=$((domain + 1)); [ "$domain" -le 232 ] || domain=120; export EXO_DDS_DOMAIN=$domain; }
# the real-time loop runs under SCHED_FIFO where this machine allows it (as root), else normally
rt=()
if chrt -f 1 true 2>/dev/null; then rt=(--rt-priority 20); fi
assist=$models/scenarios/forward_push_500n_impaired_exo_assist_falls.yaml
alone=$models/scenarios/forward_push_350n_impaired_mild_human_falls.yaml
standing=$models/scenarios/quiet_standing_exo_zero_torque.yaml
logs=(truth.csv human.csv cuffs.csv exo.csv controller.csv)

# --- lockstep ----------------------------------------------------------------------------------
# 1. the three processes give the in-process run's logs byte for byte, and its summary
next_domain
d=$tmp/lockstep; mkdir -p "$d"
"$bin/exo_scenario" run "$assist" --out "$d/inproc" > /dev/null || fail "in-process run"
"$bin/exo_record" --scenario "$assist" --out "$d/dds" --mcap "$d/run.mcap" > "$d/rec.out" 2> "$d/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_controller" --hardware dds --scenario "$assist" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
"$bin/exo_sim" --scenario "$assist" --wait-recorder 2> "$d/sim.err" || fail "lockstep exo_sim exit $?"
wait "$ctl" || fail "lockstep exo_controller exit $?"
wait "$rec" || fail "lockstep exo_record exit $? (criteria)"
for f in "${logs[@]}" poses.csv human.urdf exo.urdf; do cmp -s "$d/dds/$f" "$d/inproc/$f" || fail "lockstep: $f differs from the in-process run"; done
# the poses of sim/poses, at 100 Hz: a row per 10 ticks of truth
np=$(($(wc -l < "$d/dds/poses.csv") - 1)); nt=$(($(wc -l < "$d/dds/truth.csv") - 1))
[ "$np" -eq $((nt / 10)) ] || fail "lockstep: $np rows of poses for $nt ticks"
python3 - "$d" <<'PY' || fail "lockstep summary"
import json, sys
a = json.load(open(sys.argv[1] + "/inproc/summary.json"))
b = json.load(open(sys.argv[1] + "/dds/summary.json"))
for k in ("wall_s", "realtime_factor"):
    a.pop(k, None); b.pop(k, None)
assert a == b, [k for k in a if a[k] != b.get(k)]
assert len(a["controller_steps"]) >= 1
PY
n=$(($(wc -l < "$d/dds/truth.csv") - 1))
grep -q "$n ticks, .* $n applied, 0 missed" "$d/sim.err" || fail "lockstep: not every command applied"
echo "ok 1: lockstep over DDS = in-process, byte for byte ($(wc -l < "$d/dds/truth.csv") lines of truth)"
# the same run in MCAP, read back by the official reader (@mcap/core; skipped without it): every
# truth sample the simulator published, every status the controller answered with and every pose
# sample (as many as poses.csv has: the 3D replay reads them)
node_dir=$models/../monitor/tests/node
np=$(($(wc -l < "$d/dds/poses.csv") - 1))
if command -v node > /dev/null && [ -d "$node_dir/node_modules/@mcap/core" ]; then
  node "$node_dir/read_mcap.mjs" "$d/run.mcap" "sim/truth $n" "exo/status $n" "sim/poses $np" > "$d/mcap.out" \
    || { cat "$d/mcap.out"; fail "lockstep: the MCAP file"; }
  echo "ok 1b: the run's MCAP file, read by @mcap/core: $(head -1 "$d/mcap.out")"
else
  echo "skip 1b: no Node.js or @mcap/core (scripts/setup.sh installs it)"
fi

# 2. without a controller (mode none): the simulator and the recorder alone
next_domain
d=$tmp/alone; mkdir -p "$d"
"$bin/exo_scenario" run "$alone" --out "$d/inproc" > /dev/null || fail "in-process run (alone)"
"$bin/exo_record" --scenario "$alone" --out "$d/dds" > /dev/null 2> "$d/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_sim" --scenario "$alone" --wait-recorder 2> "$d/sim.err" || fail "exo_sim (alone) exit $?"
wait "$rec" || fail "exo_record (alone) exit $?"
for f in truth.csv human.csv cuffs.csv exo.csv poses.csv; do cmp -s "$d/dds/$f" "$d/inproc/$f" || fail "alone: $f differs"; done
echo "ok 2: lockstep without a controller = in-process"

# 3. 1 % of the commands lost on the way: the simulator sends those frames again, the controller
#    answers with the command it computed; the logs do not change
next_domain
d3=$tmp/drop; mkdir -p "$d3"
"$bin/exo_record" --scenario "$assist" --out "$d3/dds" > /dev/null 2> "$d3/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_controller" --hardware dds --scenario "$assist" --test-drop-share 0.01 --test-seed 3 2> "$d3/ctl.err" & ctl=$!; pids+=($ctl)
"$bin/exo_sim" --scenario "$assist" --wait-recorder --duration-s 4 2> "$d3/sim.err" || fail "drop: exo_sim exit $?"
wait "$ctl"; wait "$rec" || true
resent=$(sed -n 's/.*frames sent again \([0-9]*\);.*/\1/p' "$d3/sim.err")
[ "${resent:-0}" -ge 10 ] || fail "drop: expected frames sent again, got '${resent:-}'"
grep -q "4000 applied, 0 missed" "$d3/sim.err" || fail "drop: a command was missed"
for f in "${logs[@]}"; do
  n=$(wc -l < "$d3/dds/$f")
  [ "$n" -eq 4001 ] || fail "drop: $f has $n lines"
  head -n "$n" "$tmp/lockstep/inproc/$f" | cmp -s - "$d3/dds/$f" || fail "drop: $f differs from the in-process run"
done
echo "ok 3: lockstep with $resent commands lost and sent again = in-process"

# 4. the controller dies mid-run: the simulator stops with exit 3 and says why; the logs stay
next_domain
d=$tmp/dies; mkdir -p "$d"
"$bin/exo_record" --scenario "$assist" --out "$d/dds" > /dev/null 2> "$d/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_controller" --hardware dds --scenario "$assist" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
"$bin/exo_sim" --scenario "$assist" --wait-recorder --command-timeout-ms 200 --max-missed 3 2> "$d/sim.err" & sim=$!; pids+=($sim)
# killed once the run is under way: lockstep runs as fast as it can, so a fixed sleep can outlast
# the whole run (4.9 s simulated in 0.8 s on 2026-12-25); the recorder writes its logs to disk
# every simulated second
for _ in $(seq 400); do
  [ -f "$d/dds/truth.csv" ] && [ "$(wc -l < "$d/dds/truth.csv")" -gt 100 ] && break
  sleep 0.025
done
kill -9 "$ctl"
rc=0; wait "$sim" || rc=$?
[ "$rc" -eq 3 ] || fail "dies: exo_sim exit $rc, expected 3"
grep -q "stopping: 3 commands missed, the limit of --max-missed (3)" "$d/sim.err" || fail "dies: no clear message"
wait "$rec" || true
[ -s "$d/dds/summary.json" ] && [ "$(wc -l < "$d/dds/truth.csv")" -gt 100 ] || fail "dies: the logs are lost"
echo "ok 4: a dead controller stops the lockstep run (exit 3, message, logs kept)"

# 5. no controller at all: a clear message, exit 3
next_domain
rc=0; "$bin/exo_sim" --scenario "$assist" --wait-s 1 2> "$tmp/none.err" || rc=$?
[ "$rc" -eq 3 ] && grep -q "no controller on DDS domain $domain" "$tmp/none.err" || fail "no controller: exit $rc"
echo "ok 5: no controller -> exit 3 with a message"

# --- real time ---------------------------------------------------------------------------------
# starts recorder, controller (extra args in $ctl_args) and simulator (4 s) in real time
start_rt() {
  local dir=$1 scenario=$2
  mkdir -p "$dir"
  "$bin/exo_record" --scenario "$scenario" --out "$dir/dds" --realtime > /dev/null 2> "$dir/rec.err" & rec=$!; pids+=($rec)
  "$bin/exo_controller" --hardware dds --scenario "$scenario" --realtime --exit-with-sim "${rt[@]}" ${ctl_args:-} 2> "$dir/ctl.err" & ctl=$!; pids+=($ctl)
  "$bin/exo_sim" --scenario "$scenario" --realtime --wait-recorder --wait-controller --duration-s "${sim_s:-4}" "${rt[@]}" ${sim_args:-} 2> "$dir/sim.err" & sim=$!; pids+=($sim)
}

# 6. kill -9 of the controller: zero torque within 3 ticks of the last fresh command, reported
next_domain
#    (killed 3.5 s after the start: calibrated for 2 s and commanding torque); with the DDS
#    deadline QoS on both sides, which sees it too
d=$tmp/kill; ctl_args="--dds-deadline"; sim_args="--dds-deadline"; sim_s=5; start_rt "$d" "$assist"
sleep 3.5; kill -9 "$ctl"
wait "$sim" || fail "kill: exo_sim exit $?"
wait "$rec" || true; sim_s=4; ctl_args=""; sim_args=""
grep -q "no fresh command for 3 ticks" "$d/sim.err" || fail "kill: the simulator did not report it"
grep -q "DDS deadline (3 ms) missed [1-9][0-9]* times on exo/command" "$d/sim.err" || fail "kill: no DDS deadline miss reported"
python3 - "$d/dds" <<'PY' || fail "kill: zero torque not applied within 3 ticks"
import csv, sys
d = sys.argv[1]
timing = list(csv.DictReader(open(d + "/timing_sim.csv")))
exo = {round(float(r["time_s"]) * 1000): r for r in csv.DictReader(open(d + "/exo.csv"))}
# the last tick on which a fresh command came
last = max(int(r["tick"]) for r, prev in zip(timing[1:], timing) if r["input_tick"] != prev["input_tick"] and r["period_us"] != "0.00")
after = [r for r in timing if int(r["tick"]) > last and r["period_us"] != "0.00"]
on = next(int(r["tick"]) for r in after if r["watchdog_active"] == "1")
ticks = [int(r["tick"]) for r in timing]
assert on - last <= 3, (last, on, [r for r in timing if last - 2 <= int(r["tick"]) <= on + 1],
                        [(a, b) for a, b in zip(ticks, ticks[1:]) if b != a + 1])
cols = [c for c in next(iter(exo.values())) if c.startswith("tau_command_")]
# the command applied during tick k is the one logged with tick k (its truth)
zero_from = on  # the watchdog zeroes the command before the tick is stepped
assert all(float(exo[k][c]) == 0.0 for k in exo if k >= zero_from for c in cols), "torque after the watchdog"
assert any(abs(float(exo[k][c])) > 0.0 for k in exo if k <= last for c in cols), "no torque before the kill"
print("last fresh command at tick %d, watchdog on at tick %d, zero torque from tick %d" % (last, on, zero_from))
PY
echo "ok 6: kill -9 of the controller -> zero torque within 3 ticks; DDS deadline $(grep -o "missed [0-9]* times on exo/command" "$d/sim.err")"

# 7. the controller starts first and waits for the simulator
next_domain
d=$tmp/first; mkdir -p "$d"
"$bin/exo_controller" --hardware dds --scenario "$assist" --realtime --exit-with-sim "${rt[@]}" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
sleep 1
# under --rt-priority 20: the loop thread SCHED_FIFO 20, DDS's receive threads 19, the others
# (events, the flow controller that busy-waits for a writer's mutex) normal at nice -10
if [ ${#rt[@]} -gt 0 ]; then
  ps -L -o tid=,cls=,rtprio=,ni= -p "$ctl" > "$d/threads"
  read -r tid0 cls0 prio0 _ < "$d/threads"
  [ "$tid0" = "$ctl" ] && [ "$cls0" = FF ] && [ "$prio0" = 20 ] || fail "first: loop thread $(head -1 "$d/threads")"
  n_recv=$(awk '$2 == "FF" && $3 == 19' "$d/threads" | wc -l)
  n_norm=$(awk '$2 == "TS" && $4 == -10' "$d/threads" | wc -l)
  [ "$n_recv" -ge 1 ] && [ "$n_norm" -ge 1 ] && [ $((1 + n_recv + n_norm)) -eq "$(wc -l < "$d/threads")" ] ||
    fail "first: thread scheduling: $(tr '\n' ';' < "$d/threads")"
  grep -q "real time: loop thread SCHED_FIFO 20, $n_recv receive threads SCHED_FIFO 19" "$d/ctl.err" ||
    fail "first: no real-time line in $(cat "$d/ctl.err")"
fi
"$bin/exo_sim" --scenario "$assist" --realtime --duration-s 3 "${rt[@]}" 2> "$d/sim.err" || fail "first: exo_sim exit $?"
wait "$ctl" || fail "first: exo_controller exit $?"
applied=$(sed -n 's/.*commands: \([0-9]*\) applied.*/\1/p' "$d/sim.err")
# (the simulator does not wait here: discovering the controller took 0.1-0.75 s in these runs)
[ "${applied:-0}" -ge 1800 ] || fail "first: only ${applied:-0} of 3000 commands applied"
echo "ok 7: controller started before the simulator: $applied of 3000 commands applied${rt:+; threads: loop FIFO 20, $n_recv receive FIFO 19, $n_norm normal at nice -10}"

# 8. a restarted controller resumes from the measured state without a torque jump
next_domain
#    (quiet standing in zero-torque mode: the controller calibrates for 2 s, commands torque, is
#    killed 4 s after the start and restarted 0.5 s later, calibrates again from the measured
#    state and goes on)
d=$tmp/restart; ctl_args=""; sim_s=9; start_rt "$d" "$standing"
sleep 4; kill -9 "$ctl"; sleep 0.5
"$bin/exo_controller" --hardware dds --scenario "$standing" --realtime --exit-with-sim "${rt[@]}" 2> "$d/ctl2.err" & ctl=$!; pids+=($ctl)
wait "$sim" || fail "restart: exo_sim exit $?"
wait "$ctl" || true; wait "$rec" || true; sim_s=4
python3 - "$d/dds" <<'PY' || fail "restart: torque jump or no resumption"
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/exo.csv")))
cols = [c for c in rows[0] if c.startswith("tau_command_")]
t = [float(r["time_s"]) for r in rows]
tau = [[float(r[c]) for c in cols] for r in rows]

# the torque is off after the kill, then back
resumed = [i for i in range(1, len(tau)) if any(tau[i]) and not any(tau[i - 1]) and t[i] > 3.6]
assert resumed, "the restarted controller never commanded torque"
i0 = resumed[0]
jump = max(max(abs(a - b) for a, b in zip(tau[i], tau[i - 1])) for i in range(i0, min(len(tau), i0 + 300)))
# the first controller's last 300 ticks of torque before the kill
killed = max(i for i in range(i0) if any(tau[i]))
first = next(i for i in range(len(tau)) if any(tau[i]))
assert killed - first >= 300, "the first controller commanded torque for %d ticks only" % (killed - first)
steady = max(max(abs(a - b) for a, b in zip(tau[i], tau[i - 1])) for i in range(killed - 300, killed))
assert steady > 0.0
print("torque back at t = %.3f s; largest step per tick after it %.3f Nm (before the kill %.3f Nm)" % (t[i0], jump, steady))
assert jump <= max(0.5, 2.0 * steady), (jump, steady)
PY
echo "ok 8: restarted controller resumes without a torque jump"

# 9. dropped and reordered commands are counted and never applied out of order
next_domain
d=$tmp/faults; ctl_args="--test-drop-share 0.05 --test-delay-share 0.05 --test-seed 7"; start_rt "$d" "$assist"
wait "$sim" || fail "faults: exo_sim exit $?"
wait "$ctl" || true; wait "$rec" || true; ctl_args=""
python3 - "$d/dds" <<'PY' || fail "faults: not counted, or applied out of order"
import csv, sys
timing = [r for r in csv.DictReader(open(sys.argv[1] + "/timing_sim.csv")) if r["period_us"] != "0.00"]
ticks = [int(r["input_tick"]) for r in timing]
assert all(b >= a for a, b in zip(ticks, ticks[1:])), "a command older than one applied was applied"
last = timing[-1]
assert int(last["inputs_stale"]) >= 20, last
assert int(last["inputs_lost"]) >= 100, last
assert int(last["inputs_invalid"]) == 0, last
print("stale (reordered) %s, lost %s, invalid %s" % (last["inputs_stale"], last["inputs_lost"], last["inputs_invalid"]))
PY
grep -q "test faults: [0-9]* commands dropped, [0-9]* sent late" "$d/ctl.err" || fail "faults: the controller did not report them"
echo "ok 9: dropped and reordered commands counted, never applied out of order"

# 10. a push sent with exo_push reaches the running simulator
next_domain
d=$tmp/push; mkdir -p "$d"
# (exo_record without --realtime: it tells from the simulator's timing)
"$bin/exo_record" --scenario "$alone" --out "$d/dds" > /dev/null 2> "$d/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_sim" --scenario "$alone" --realtime --wait-recorder --duration-s 5 "${rt[@]}" 2> "$d/sim.err" & sim=$!; pids+=($sim)
sleep 1.5
"$bin/exo_push" --force-n 77 --direction-deg 90 --duration-s 0.2 --profile step > "$d/push.out" || fail "exo_push exit $?"
wait "$sim" || fail "push: exo_sim exit $?"
wait "$rec" || true
grep -q "push sent: 77 N at 90 deg" "$d/push.out" || fail "push: exo_push output"
grep -q "the simulator runs in real time: pairing as --realtime" "$d/rec.err" || fail "push: exo_record did not tell real time"
python3 - "$d/dds" <<'PY' || fail "push: no 77 N to the left in the truth"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1] + "/truth.csv")) if abs(float(r["push_force_y_n"]) - 77.0) < 1e-6]
assert 150 <= len(rows) <= 250, len(rows)
assert all(abs(float(r["push_force_x_n"])) < 1e-6 for r in rows)
PY
rc=0; "$bin/exo_push" --wait-s 0.5 > /dev/null 2> "$tmp/push.err" || rc=$?
[ "$rc" -eq 3 ] && grep -q "no simulator" "$tmp/push.err" || fail "exo_push without a simulator: exit $rc"
echo "ok 10: exo_push reaches the simulator"

# --- bad input ---------------------------------------------------------------------------------
expect2() {  # expect2 "message" command...
  local msg=$1; shift
  local rc=0
  "$@" > /dev/null 2> "$tmp/bad.err" || rc=$?
  [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
  grep -q -- "$msg" "$tmp/bad.err" || fail "'$*': no message '$msg': $(cat "$tmp/bad.err")"
}
expect2 "expected an integer in \[0, 232\]" "$bin/exo_sim" --scenario "$assist" --domain 999
expect2 "EXO_DDS_DOMAIN: value 'x'" env EXO_DDS_DOMAIN=x "$bin/exo_sim" --scenario "$assist"
expect2 "--scenario FILE is required" "$bin/exo_sim"
expect2 "unknown option '--speed'" "$bin/exo_sim" --scenario "$assist" --speed 2
expect2 "--hardware can runs in real time only" "$bin/exo_controller" --hardware can --scenario "$assist"
expect2 "--dds-deadline is for --realtime" "$bin/exo_sim" --scenario "$assist" --dds-deadline
expect2 "exo.mode is none" "$bin/exo_controller" --hardware dds --scenario "$alone"
expect2 "--force-n '9000'" "$bin/exo_push" --force-n 9000
expect2 "nope.yaml" "$bin/exo_record" --scenario "$tmp/nope.yaml" --out "$tmp/x"
echo "ok 11: bad input exits 2 with a message"
echo "all DDS loop tests passed"
