#!/usr/bin/env bash
# The CAN back-ends of exo_controller in the real-time loop, on the user-space bus between
# processes (udp), with exo_drive_emu as the drives:
#   1. bench HIL (--hardware mixed): the left knee is an emulated drive, the rest simulated; the
#      200 N push scenario still passes, the bench joint's measured torque is in the logs, the
#      candump log is readable (the left knee: the controller's first step after this push is the
#      left leg's; the human absorbs 200 N, so whether a second, right step comes depends on how
#      the loaded host delays the frames);
#   2. an EMCY from the drive mid-run: the joint goes to zero torque and stays there; SIGUSR1
#      resets it and it runs again;
#   3. the whole exoskeleton on drives (--hardware can), one bus per leg: six drives up;
#   4. bad input: bus overload refused with what would fit, missing joints, lockstep, bad files.
# Usage: can_loop_test.sh BIN_DIR MODELS_DIR  (BIN_DIR: the programs, build/<preset>/bin)
set -euo pipefail
bin=$1
models=$2
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  [ -n "${KEEP_TMP:-}" ] && echo "kept $tmp" >&2 || rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$tmp"/*/*.err; do [ -f "$f" ] && { echo "--- $f" >&2; tail -8 "$f" >&2; }; done
  exit 1
}
export EXO_DDS_DOMAIN=$((40 + $$ % 60))
port=$((47200 + ($$ % 400) * 2))
rt=()
if chrt -f 1 true 2>/dev/null; then rt=(--rt-priority 20); fi
# the paper's controller (it leads a step at the 200 N push, which the person would absorb: the
# bench joint gets a torque to follow; the default assists only steps the person takes)
sed 's/exo: {mode: assist, preset: w3}/exo: {mode: assist, preset: w3, controller: paper}/' \
  "$models/scenarios/forward_push_200n_exo_assist.yaml" > "$tmp/push_paper.yaml"
grep -q "controller: paper" "$tmp/push_paper.yaml" || fail "the push scenario's exo line changed"
sc=$tmp/push_paper.yaml
# the example joint maps on this run's own ports, with a TPDO timeout of 50 cycles: this shared
# 2-core host stops the real-time processes now and then (SYNC gaps p99 1.5 ms, up to ~4 ms often,
# once 29 ms in a run.sh --hil run: both exo_sim and exo_controller, in timing_*.csv), and these
# cases are about the loop, not the timeout (tested to the cycle in exo_hil_tests)
sed -e "s/udp:47100/udp:$port/" -e "s/pdo_timeout_cycles: 10 /pdo_timeout_cycles: 50 /" \
  "$models/hil/bench_right_knee.yaml" > "$tmp/bench50.yaml"
grep -q "pdo_timeout_cycles: 50 " "$tmp/bench50.yaml" || fail "could not set the TPDO timeout"
sed -e "s/right_knee_flex_ext/left_knee_flex_ext/" "$tmp/bench50.yaml" > "$tmp/bench50_left.yaml"
sed -e "s/udp:47110/udp:$port/" -e "s/udp:47111/udp:$((port + 1))/" \
  -e "s/pdo_timeout_cycles: 3}/pdo_timeout_cycles: 50}/" "$models/hil/exo_two_buses.yaml" > "$tmp/exo.yaml"

# drives_ok CTL_ERR CAN_LOG N: the N drives ended operational; a drive that ended in a TPDO
# timeout passes only when the candump log shows the loop itself stalled for the whole timeout
# (this shared host stops both real-time processes for up to ~30 ms now and then: measured in
# timing_*.csv and the SYNC gaps), which the fault reaction then handled as it should
drives_ok() {
  python3 - "$@" <<'PY'
import re, sys
err, log, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
ends = re.findall(r"^exo_controller: (\w+) \(bus .*\): (operational|fault \((.*)\)), \d+ boot-ups seen$",
                  open(err).read(), re.M)
assert len(ends) == n, f"{len(ends)} drive summaries, expected {n}"
bad = [(j, f) for j, st, f in ends if st != "operational"]
if bad:
    sync = [float(l[1:l.index(")")]) for l in open(log) if " 080#" in l]
    gap = max((b - a) * 1000 for a, b in zip(sync, sync[1:]))
    assert all(f == "TPDO timeout" for _, f in bad), bad
    assert gap >= 9.5, f"{bad}, but the loop's longest SYNC gap was only {gap:.1f} ms"
    print(f"note: {bad} after a stall of the loop itself ({gap:.1f} ms between two SYNCs)")
PY
}

# run_mixed DIR DURATION JOINT_MAP EMU_ARGS...: emulated drive(s), recorder, controller (mixed), simulator
run_mixed() {
  local d=$1 dur=$2 map=$3; shift 3
  mkdir -p "$d"
  # the drive is a device of its own: above the loop's priority, as it would not share its CPUs
  "$bin/exo_drive_emu" --joints "$map" ${rt:+--rt-priority 30} "$@" 2> "$d/emu.err" & emu=$!; pids+=($emu)
  "$bin/exo_record" --scenario "$sc" --out "$d/rec" --realtime > "$d/rec.out" 2> "$d/rec.err" & rec=$!; pids+=($rec)
  "$bin/exo_controller" --hardware mixed --joints "$map" --scenario "$sc" --realtime \
    --exit-with-sim "${rt[@]}" --can-log "$d/can.log" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
  "$bin/exo_sim" --scenario "$sc" --realtime --wait-recorder --wait-controller --duration-s "$dur" \
    "${rt[@]}" 2> "$d/sim.err" & sim=$!; pids+=($sim)
}

# --- 1. bench HIL -------------------------------------------------------------------------------
d=$tmp/mixed
run_mixed "$d" 7 "$tmp/bench50_left.yaml"
wait "$sim" || fail "mixed: exo_sim exit $?"
wait "$ctl" || fail "mixed: exo_controller exit $?"
wait "$rec" || fail "mixed: exo_record exit $? (the scenario's criteria: $(tail -1 "$d/rec.out"))"
kill "$emu"; wait "$emu" || true
grep -q "PASS" "$d/rec.out" || fail "mixed: the push scenario did not pass"
grep -q "left_knee_flex_ext (bus .*): operation enabled, cyclic synchronous torque" "$d/ctl.err" \
  || fail "mixed: the drive was not brought up"
drives_ok "$d/ctl.err" "$d/can.log" 1 || fail "mixed: the drive did not stay operational"
grep -q "bus bench (udp:$port, 1000 kbit/s): 1 drive at 1000 Hz" "$d/ctl.err" || fail "mixed: no bus load line"
/usr/bin/env python3 - "$d" <<'PY' || fail "mixed: logs"
import csv, re, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/rec/exo.csv")))
knee = [float(r["tau_applied_left_knee_flex_ext_nm"]) for r in rows]
cmd = [float(r["tau_command_left_knee_flex_ext_nm"]) for r in rows]
peak = max(abs(x) for x in knee)
assert peak > 5.0, f"the bench knee's torque peaked at {peak:.2f} Nm only"
# the simulator applied what the drive measured, as it was (no actuator model in between); where
# the command is exactly zero its watchdog may have switched to its own actuator (friction)
bench = [(a, c) for a, c in zip(knee, cmd) if c != 0.0]
assert len(bench) > 200, len(bench)  # the recovery step (standing: below one per mille)
assert all(abs(a - c) < 1e-9 for a, c in bench), "applied differs from the measured torque"
# the drive's torque comes in steps of its per mille resolution: 0.22 Nm x 280.8 / 1000
q = 0.22 * 280.8 / 1000
off = max(abs(c / q - round(c / q)) for c in cmd)
assert off < 1e-6, f"not in per mille steps of the rated torque: {off}"
lines = open(d + "/can.log").read().splitlines()
pat = re.compile(r"^\(\d+\.\d{6}\) \S+ [0-9A-F]{3}#([0-9A-F]{2})*$")
bad = [l for l in lines if not pat.match(l)]
assert not bad, bad[:3]
tpdo = sum(1 for l in lines if " 181#" in l)
sync = sum(1 for l in lines if " 080#" in l)
assert tpdo > 6500 and sync > 6500, (tpdo, sync)
print(f"ok 1: bench HIL over CAN: the push scenario passes; bench knee torque peak {peak:.1f} Nm, "
      f"applied as measured; {len(lines)} candump lines ({sync} SYNC, {tpdo} TPDO1)")
PY

# --- 2. an EMCY mid-run, then a reset -------------------------------------------------------------
# the drive faults at 1 s; the push at 3 s comes while it is faulted; the reset follows 2.5 s after
# the controller reported the fault (not a wall-clock time from the start: joining DDS takes
# 0-1 s), and a second push at 5 s gives a step with torque after it
d=$tmp/emcy
sed 's/^  - {start_s: 3.0, duration_s: 0.1, force_n: 200, direction_deg: 0, profile: half_sine}$/&\n  - {start_s: 5.0, duration_s: 0.1, force_n: 200, direction_deg: 0, profile: half_sine}/' \
  "$tmp/push_paper.yaml" > "$tmp/push_twice.yaml"
[ "$(grep -c "start_s:" "$tmp/push_twice.yaml")" -eq 2 ] || fail "emcy: the second push"
sc_one=$sc sc=$tmp/push_twice.yaml
run_mixed "$d" 7 "$tmp/bench50.yaml" --emcy-after-s 1.0
for _ in $(seq 100); do grep -q "until reset" "$d/ctl.err" 2> /dev/null && break; sleep 0.1; done
sleep 2.5
kill -USR1 "$ctl"
wait "$sim" || fail "emcy: exo_sim exit $?"
wait "$ctl" || fail "emcy: exo_controller exit $?"
wait "$rec" || true
kill "$emu"; wait "$emu" || true
grep -q "right_knee_flex_ext (bus .*): EMCY: EMCY 0x2310, error register 0x03; zero torque, disable voltage, until reset" "$d/ctl.err" \
  || fail "emcy: the fault was not reported"
grep -q "right_knee_flex_ext: reset requested after EMCY" "$d/ctl.err" || fail "emcy: no reset"
[ "$(grep -c "operation enabled, cyclic synchronous torque" "$d/ctl.err")" -eq 2 ] || fail "emcy: not enabled again after the reset"
/usr/bin/env python3 - "$d" <<'PY' || fail "emcy: logs"
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/rec/exo.csv")))
drives = {r["time_s"]: r for r in csv.DictReader(open(d + "/rec/drives.csv"))}
assert len(drives) > len(rows) - 100, (len(drives), len(rows))
rows = [r for r in rows if r["time_s"] in drives]
# what the simulator was given for the bench knee: the drive's measured torque (its own actuator's
# friction when its watchdog struck is not the drive's)
knee = [float(r["tau_command_right_knee_flex_ext_nm"]) for r in rows]
state = [drives[r["time_s"]]["right_knee_flex_ext_drive"] for r in rows]
fault = [drives[r["time_s"]]["right_knee_flex_ext_fault"] for r in rows]
faulted = [i for i, f in enumerate(fault) if f == "EMCY"]
assert len(faulted) > 1000, len(faulted)
assert all(state[i] == "fault" for i in faulted)
held = max(abs(knee[i]) for i in faulted[20:])  # the drive's current decays over a few cycles
assert held < 1e-9, f"torque while faulted: {held}"
later = [i for i in range(faulted[-1], len(rows)) if state[i] == "operational"]
assert later and max(abs(knee[i]) for i in later) > 1.0, "no torque after the reset"
t = lambda i: float(rows[i]["time_s"])
print(f"ok 2: EMCY mid-run: the bench knee faulted at t = {t(faulted[0]):.3f} s, zero torque until "
      f"the reset at {t(faulted[-1]):.3f} s (the push at 3 s included), torque again after it (5 s)")
PY

sc=$sc_one

# --- 3. every joint on a drive, one bus per leg --------------------------------------------------
d=$tmp/can; mkdir -p "$d"
standing=$models/scenarios/quiet_standing_exo_zero_torque.yaml
"$bin/exo_drive_emu" --joints "$tmp/exo.yaml" ${rt:+--rt-priority 30} 2> "$d/emu.err" & emu=$!; pids+=($emu)
"$bin/exo_controller" --hardware can --joints "$tmp/exo.yaml" --scenario "$standing" --realtime \
  --exit-with-sim "${rt[@]}" --can-log "$d/can.log" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
"$bin/exo_sim" --scenario "$standing" --realtime --wait-controller --duration-s 2 "${rt[@]}" 2> "$d/sim.err" \
  || fail "can: exo_sim exit $?"
wait "$ctl" || fail "can: exo_controller exit $?"
kill "$emu"; wait "$emu" || true
[ "$(grep -c "operation enabled, cyclic synchronous torque" "$d/ctl.err")" -eq 6 ] || fail "can: not six drives up"
drives_ok "$d/ctl.err" "$d/can.log" 6 || fail "can: not six drives operational at the end"
grep -q "bus left (udp:$port, 1000 kbit/s): 3 drives at 1000 Hz, .* (62.4 %) nominal, .* (75.3 %) with worst-case" "$d/ctl.err" \
  || fail "can: bus load line"
echo "ok 3: the whole exoskeleton on six emulated drives, one bus per leg"

# --- 4. bad input -----------------------------------------------------------------------------
expect2() {
  local want=$1; shift
  set +e; "$@" > "$tmp/out" 2>&1; local rc=$?; set -e
  [ "$rc" -eq 2 ] || fail "expected exit 2 from $*, got $rc: $(cat "$tmp/out")"
  grep -qF -- "$want" "$tmp/out" || fail "expected '$want' from $*: $(cat "$tmp/out")"
}
ctl="$bin/exo_controller"
expect2 "6 drives at 1000 Hz, 13.2 frames per cycle, 1196 bits (119.6 %) nominal" \
  "$ctl" --hardware can --joints "$models/hil/exo_one_bus_too_many.yaml" --scenario "$sc" --realtime
expect2 "this bus fits 3 such drives at 1000 Hz, or these 6 at up to 550 Hz" \
  "$ctl" --hardware can --joints "$models/hil/exo_one_bus_too_many.yaml" --scenario "$sc" --realtime
expect2 "--hardware can needs a drive for every joint; missing: left_hip_abd_add" \
  "$ctl" --hardware can --joints "$tmp/bench50.yaml" --scenario "$sc" --realtime
expect2 "--hardware mixed runs in real time only" "$ctl" --hardware mixed --joints "$tmp/bench50.yaml" --scenario "$sc"
expect2 "--hardware mixed needs --joints FILE" "$ctl" --hardware mixed --scenario "$sc" --realtime
expect2 "are for --hardware can or mixed" "$ctl" --hardware dds --joints "$tmp/bench50.yaml" --scenario "$sc"
sed 's/node: 1$/node: 300/' "$tmp/bench50.yaml" > "$tmp/badnode.yaml"
expect2 "key 'joints[0].node': value '300'" "$ctl" --hardware mixed --joints "$tmp/badnode.yaml" --scenario "$sc" --realtime
expect2 "/nonexistent.yaml" "$ctl" --hardware mixed --joints /nonexistent.yaml --scenario "$sc" --realtime
expect2 "--sdo-abort 'zz': expected a hexadecimal number" "$bin/exo_drive_emu" --bus udp:$port --node 1 --sdo-abort zz
expect2 "--joints FILE, or --bus SPEC and --node N, is required" "$bin/exo_drive_emu"
set +e; "$bin/exo_drive_emu" --bus socketcan:nosuch9 --node 1 --duration-s 1 > "$tmp/out" 2>&1; rc=$?; set -e
[ "$rc" -eq 3 ] && grep -q "socketcan:nosuch9" "$tmp/out" || fail "a bus that cannot open: $rc $(cat "$tmp/out")"
echo "ok 4: bad input: refused with exit 2 and a message naming it"
