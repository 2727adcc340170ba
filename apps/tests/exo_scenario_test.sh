#!/usr/bin/env bash
# End-to-end tests of exo_scenario: every shipped scenario passes its own criteria and writes the
# documented summary; the same scenario and seed give byte-identical logs; bad scenario files exit
# 2 with a message naming the problem. Usage: exo_scenario_test.sh EXO_SCENARIO MODELS_DIR
set -euo pipefail
run=$1
models=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. every shipped scenario meets its criteria; the summary has every documented key
n=0
for s in "$models"/scenarios/*.yaml; do
  name=$(basename "$s" .yaml)
  "$run" run "$s" --out "$tmp/$name" || fail "scenario $name"
  python3 - "$tmp/$name" <<'PY' || fail "summary of $name"
import json, os, sys
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
for key in ["fell", "fall_time_s", "steps", "controller_steps", "balance_loss_time_s", "max_dcm_excursion_m", "recovery_time_s",
            "peak_interaction", "human_effort_nm_s", "exo_positive_work_j", "realtime_factor", "passed"]:
    assert key in s, key
assert s["passed"] is True
assert s["realtime_factor"] > 1.0
for f in ["truth.csv", "human.csv", "cuffs.csv", "exo.csv"]:
    lines = open(os.path.join(d, f)).read().splitlines()
    assert len(lines) > 100, f
    header = lines[0].split(",")
    assert header[0] == "time_s" and len(lines[1].split(",")) == len(header), f
for step in s["steps"]:
    for key in ["leg", "lift_off_time_s", "touchdown_time_s", "lifted_from_m", "landed_position_m",
                "planned_position_m", "human_target_m"]:
        assert key in step, key
if s["exo_mode"] != "none":
    assert set(s["peak_interaction"]) == {"trunk", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot"}
PY
  n=$((n + 1))
done
[ "$n" -ge 8 ] || fail "only $n scenarios shipped"

# 1b. interaction: when the exo leads a step (the paper's controller, at a 200 N push the person
# would absorb) the cuffs push the human's swing thigh the way the exo drives the hip (thigh cuff
# force along x on the human ~ a hip flexion moment), and harder than in zero-torque mode
for s in forward_push_200n_exo_assist forward_push_200n_exo_zero_torque_detects; do
  sed 's/exo: {mode: \([a-z_]*\), preset: w3}/exo: {mode: \1, preset: w3, controller: paper}/' \
    "$models/scenarios/$s.yaml" > "$tmp/paper_$s.yaml"
  grep -q "controller: paper" "$tmp/paper_$s.yaml" || fail "1b: the exo line of $s changed"
  "$run" run "$tmp/paper_$s.yaml" --out "$tmp/paper_$s" > /dev/null
done
python3 - "$tmp/paper_forward_push_200n_exo_assist" "$tmp/paper_forward_push_200n_exo_zero_torque_detects" <<'PY' || fail "assist interaction"
import csv, json, os, sys
assist, zero = sys.argv[1], sys.argv[2]
c = list(csv.DictReader(open(os.path.join(assist, "controller.csv"))))
e = list(csv.DictReader(open(os.path.join(assist, "exo.csv"))))
k = list(csv.DictReader(open(os.path.join(assist, "cuffs.csv"))))
agree = total = 0
for ci, ei, ki in zip(c, e, k):
    if ci["step_active"] != "1":
        continue
    leg = ci["swing_leg"]
    cmd = float(ei["tau_command_%s_hip_flex_ext_nm" % leg])
    fx = float(ki["%s_thigh_force_x_n" % leg])
    if abs(cmd) > 3.0:
        total += 1
        agree += (cmd > 0) == (fx > 0)
assert total > 100, total
# the human steps by itself too, so the thigh also moves on its own: most, not all, ticks agree
assert agree >= 0.8 * total, (agree, total)
# the mean swing-thigh cuff force while the controller steps, against zero-torque (where the
# human's own steps make the cuffs carry the exo's legs)
def swing_thigh_force(run):
    c = list(csv.DictReader(open(os.path.join(run, "controller.csv"))))
    k = list(csv.DictReader(open(os.path.join(run, "cuffs.csv"))))
    f = [abs(float(ki["%s_thigh_force_x_n" % ci["swing_leg"]])) for ci, ki in zip(c, k) if ci["step_active"] == "1"]
    return sum(f) / len(f)
fa, fz = swing_thigh_force(assist), swing_thigh_force(zero)
assert fa > 1.5 * fz, (fa, fz)
print("assist: thigh cuff agrees with the hip command on %d of %d ticks; mean swing-thigh force %.1f N vs %.1f N in zero-torque" % (agree, total, fa, fz))
PY

# 1c. the stepping state machine (HUMAN_MODEL.md B5): beyond the ankle strategy the virtual human
# steps forward by itself, alone and wearing the exo in zero-torque, the swing lasting about its
# set 0.35 s, the foot landing near its own Hof target; alone it stands again after the step (the
# zero-torque run falls 4 s later, after five steps: seed 1 is one of the draws that do)
for name in forward_push_300n_human_steps_recovers forward_push_400n_exo_zero_torque_human_steps_falls; do
  python3 - "$tmp/$name" <<'PY' || fail "stepping in $name"
import json, os, sys
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
if s["exo_mode"] == "none":
    assert s["fell"] is False, s["fall_time_s"]
else:
    assert s["fell"] and s["fall_time_s"] > 6.0, (s["fell"], s["fall_time_s"])  # 3 s after the push
first = s["steps"][0]
length = first["landed_position_m"][0] - first["lifted_from_m"][0]
swing = first["touchdown_time_s"] - first["lift_off_time_s"]
assert first["human_target_m"] is not None, first
assert 0.12 < length < 0.7, length
assert 0.26 < swing < 0.45, swing
assert 3.2 < first["lift_off_time_s"] < 3.45, first  # push at 3.0 s: CNS delay + reaction + unloading
miss = ((first["landed_position_m"][0] - first["human_target_m"][0]) ** 2 +
        (first["landed_position_m"][1] - first["human_target_m"][1]) ** 2) ** 0.5
assert miss < 0.06, miss
if s["exo_mode"] != "none":
    assert len(s["controller_steps"]) >= 1
print("%s: stepped %.2f m forward in %.2f s, %.3f m from its target, %s" % (s["scenario"], length, swing, miss, "falls at %.2f s" % s["fall_time_s"] if s["fell"] else "stands"))
PY
done

# 1d. a lateral push gives a side step of the virtual human's own, the way of the push, and it
# stands; a larger one, side steps and a fall
python3 - "$tmp/lateral_push_300n_right_human_side_step_recovers" "$tmp/lateral_push_375n_right_human_side_steps_falls" <<'PY' || fail "lateral step"
import json, os, sys
s = json.load(open(os.path.join(sys.argv[1], "summary.json")))
own = [x for x in s["steps"] if x["human_target_m"] is not None]
assert own and s["fell"] is False, s["steps"]
dy = own[0]["landed_position_m"][1] - own[0]["lifted_from_m"][1]
assert dy < -0.05, (own[0]["leg"], dy)  # to the right, the way of the push (a side step, or a crossover)
big = json.load(open(os.path.join(sys.argv[2], "summary.json")))
assert big["fell"] is True and len(big["steps"]) >= 1, big["steps"]
print("lateral push: the %s foot stepped %.2f m to the right and stood; at 375 N %d steps and a fall"
      % (own[0]["leg"], -dy, len(big["steps"])))
PY

# 1e. the impaired user wearing the exo. The default controller assists the step the person takes,
# with the person's leg, from the person's lift-off (step.start: lift_off); the paper's
# (exo.controller: paper) leads the step at its balance loss and the person follows it, earlier
# than the person's own step in zero torque. At 400 N and 500 N the user falls either way
for force in 400 500; do
  sed 's/exo: {mode: assist, preset: w3}/exo: {mode: assist, preset: w3, controller: paper}/' \
    "$models/scenarios/forward_push_${force}n_impaired_exo_assist_falls.yaml" > "$tmp/paper_$force.yaml"
  grep -q "controller: paper" "$tmp/paper_$force.yaml" || fail "1e: the exo line of the $force N scenario changed"
  "$run" run "$tmp/paper_$force.yaml" --out "$tmp/paper_$force" > /dev/null
done
python3 - "$tmp" <<'PY' || fail "impaired user, assisted step"
import json, os, sys
def summary(name):
    return json.load(open(os.path.join(sys.argv[1], name, "summary.json")))
def own(s):
    return [x for x in s["steps"] if x["human_target_m"] is not None][0]
for force in (400, 500):
    a = summary("forward_push_%dn_impaired_exo_assist_falls" % force)
    z = summary("forward_push_%dn_impaired_exo_zero_torque_falls" % force)
    p = summary("paper_%d" % force)
    assert a["fell"] is True and z["fell"] is True and p["fell"] is True, (a["fell"], z["fell"], p["fell"])
    assert a["controller_preset"] == "default" and p["controller_preset"] == "paper"
    sa, sz, sp = own(a), own(z), own(p)
    assisted = [c for c in a["controller_steps"] if c["foot_lifted"]][0]
    assert assisted["leg"] == sa["leg"], (assisted, sa)
    assert abs(assisted["foot_off_time_s"] - sa["lift_off_time_s"]) < 0.02, (assisted, sa)
    assert sp["leg"] == p["controller_steps"][0]["leg"], (sp, p["controller_steps"][0])
    assert sp["lift_off_time_s"] < sz["lift_off_time_s"] - 0.1, (sp, sz)
    print("impaired user, %d N: default assists its own %s step from %.3f s; the paper's leads its %s leg at %.3f s, its own in zero torque at %.3f s; falls at %.2f / %.2f / %.2f s"
          % (force, sa["leg"], assisted["foot_off_time_s"], sp["leg"], sp["lift_off_time_s"], sz["lift_off_time_s"], a["fall_time_s"], p["fall_time_s"], z["fall_time_s"]))
PY

# 1g. no false alarm in quiet standing: the default detector follows the sway (balance_loss
# .tracking_s) and a minute passes without a balance loss; the paper's ellipse, fixed at its 2 s
# calibration, fires (docs/controller.md: 10 minutes, 31 / 14 / 11 false detections for three
# subjects, none with the default)
s="$models/scenarios/quiet_standing_60s_exo_zero_torque.yaml"
sed -e 's/exo: {mode: zero_torque, preset: w3}/exo: {mode: zero_torque, preset: w3, controller: paper}/' \
    -e 's/, max_controller_steps: 0}/}/' "$s" > "$tmp/quiet_paper.yaml"
grep -q "controller: paper" "$tmp/quiet_paper.yaml" || fail "1g: $s changed its exo line"
"$run" run "$tmp/quiet_paper.yaml" --out "$tmp/quiet_paper" > /dev/null
python3 - "$tmp/quiet_standing_60s_exo_zero_torque" "$tmp/quiet_paper" <<'PY' || fail "false alarms in quiet standing"
import json, os, sys
d = json.load(open(os.path.join(sys.argv[1], "summary.json")))
p = json.load(open(os.path.join(sys.argv[2], "summary.json")))
assert d["balance_loss_time_s"] is None and len(d["controller_steps"]) == 0, d["controller_steps"]
assert p["balance_loss_time_s"] is not None, "the paper's detector must fire, or this shows nothing"
print("60 s of quiet standing: no balance loss (default), the paper's first at %.1f s" % p["balance_loss_time_s"])
PY

# 1f. the controller's CoM model: on the same run the estimate through the legs' kinematics tracks
# the true DCM during and after the push far better than the paper's rigid pendulum tilted with the
# trunk (the trunk bends at the hips when pushed); both are reported in the summary. With the
# paper's rules (the step begins at the detection), and with the default's lift-off start, where
# the legs' estimate jumped by up to 1.33 m after a touchdown while it averaged both feet by their
# loads (docs/controller.md, "The legs' estimate after a touchdown")
s="$models/scenarios/forward_push_500n_exo_zero_torque_human_steps_recovers.yaml"
grep -q "exo: {mode: zero_torque, preset: w3}" "$s" || fail "1f: $s changed its exo line"
sed 's/exo: {mode: zero_torque, preset: w3}/exo: {mode: zero_torque, preset: w3, controller: paper}/' "$s" > "$tmp/pendulum.yaml"
sed 's/exo: {mode: zero_torque, preset: w3}/exo: {mode: zero_torque, preset: w3, controller: paper, com_model: leg_kinematics}/' "$s" > "$tmp/kinematic.yaml"
sed 's/exo: {mode: zero_torque, preset: w3}/exo: {mode: zero_torque, preset: w3, com_model: leg_kinematics}/' "$s" > "$tmp/kinematic_lift_off.yaml"
"$run" run "$tmp/pendulum.yaml" --out "$tmp/pendulum" > /dev/null
"$run" run "$tmp/kinematic.yaml" --out "$tmp/kinematic" > /dev/null
"$run" run "$tmp/kinematic_lift_off.yaml" --out "$tmp/kinematic_lift_off" > /dev/null
python3 - "$tmp/pendulum" "$tmp/kinematic" "$tmp/kinematic_lift_off" <<'PY' || fail "CoM model comparison"
import json, os, sys
p, k, l = (json.load(open(os.path.join(d, "summary.json"))) for d in sys.argv[1:4])
assert p["controller_com_model"] == "trunk_pendulum" and k["controller_com_model"] == "leg_kinematics"
assert l["controller_preset"] == "default" and l["controller_com_model"] == "leg_kinematics", l
ep, ek, el = p["controller_dcm_error_m"], k["controller_dcm_error_m"], l["controller_dcm_error_m"]
assert ep["from_s"] == 3.0 and ek["from_s"] == 3.0, (ep, ek)
# measured 2026-12-18: RMS 0.093 m through the legs against 0.260 m for the pendulum
assert ek["rms"] < 0.1 and ek["rms"] < 0.4 * ep["rms"], (ep, ek)
assert ek["max"] < ep["max"], (ep, ek)
# the error at the detection is reported, and smaller through the legs (0.063 against 0.093 m)
assert 0 < ek["at_detection"] < ep["at_detection"], (ep, ek)
# lift-off start: 0.143 / 0.417 m (it was 0.189 / 1.33 m before the estimate kept to one foot)
assert el["rms"] < 0.2 and el["max"] < 0.6, el
print("DCM estimate error RMS / max: trunk pendulum %.3f / %.3f m, leg kinematics %.3f / %.3f m "
      "(with the lift-off start %.3f / %.3f m)"
      % (ep["rms"], ep["max"], ek["rms"], ek["max"], el["rms"], el["max"]))
PY

# 2. determinism: the same scenario and seed twice give byte-identical logs
s="$models/scenarios/diagonal_push_200n_exo_assist.yaml"
"$run" run "$s" --out "$tmp/a" > /dev/null
"$run" run "$s" --out "$tmp/b" > /dev/null
for f in truth.csv human.csv cuffs.csv exo.csv controller.csv; do
  cmp -s "$tmp/a/$f" "$tmp/b/$f" || fail "$f differs between two runs of the same seed"
done
# ... and another seed gives other sensor noise
sed 's/^seed: 1/seed: 2/' "$s" > "$tmp/seed2.yaml"
"$run" run "$tmp/seed2.yaml" --out "$tmp/c" > /dev/null
cmp -s "$tmp/a/controller.csv" "$tmp/c/controller.csv" && fail "seed 2 gives the same controller log as seed 1"

# 3. a scenario whose criteria do not hold exits 1
sed 's/criteria: {fell: false, max_steps: 0}/criteria: {fell: true}/' "$models/scenarios/forward_push_100n_human_absorbs.yaml" > "$tmp/wrong.yaml"
set +e
"$run" run "$tmp/wrong.yaml" --out "$tmp/wrong" > "$tmp/wrong.out"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "unmet criteria: exit $rc, expected 1"
grep -q "failed: fell: expected true" "$tmp/wrong.out" || fail "unmet criteria message: $(cat "$tmp/wrong.out")"
[ -f "$tmp/wrong/truth.csv" ] || fail "a failing run must still leave its logs"

# 4. bad scenario files exit 2 and name the problem
base="$models/scenarios/quiet_standing_human.yaml"
expect_bad() {
  local want=$1 file=$2
  set +e
  "$run" run "$file" --out "$tmp/bad" > /dev/null 2> "$tmp/err"
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "exit $rc for $file, expected 2"
  grep -q -- "$want" "$tmp/err" || fail "message for $(basename "$file"): $(cat "$tmp/err")"
}
grep -v '^duration_s' "$base" > "$tmp/missing.yaml"
expect_bad "key 'duration_s': missing" "$tmp/missing.yaml"
sed 's/duration_s: 10.0/duration_s: ten/' "$base" > "$tmp/type.yaml"
expect_bad "key 'duration_s': value 'ten': expected a number" "$tmp/type.yaml"
sed 's/mass_kg: 67.7/mass_kg: -67.7/' "$base" > "$tmp/mass.yaml"
expect_bad "key 'human.mass_kg': value '-67.7'" "$tmp/mass.yaml"
sed 's/mode: none/mode: turbo/' "$base" > "$tmp/mode.yaml"
expect_bad "key 'exo.mode': value 'turbo': expected one of none, zero_torque, assist" "$tmp/mode.yaml"
sed 's/exo: {mode: none, preset: w3}/exo: {mode: none, preset: w3, com_model: imu}/' "$base" > "$tmp/com.yaml"
expect_bad "key 'exo.com_model': value 'imu': expected one of trunk_pendulum, leg_kinematics" "$tmp/com.yaml"
sed 's/^seed: 1/seed: 1\ncolour: red/' "$base" > "$tmp/unknown.yaml"
expect_bad "key 'colour': unknown key" "$tmp/unknown.yaml"
sed 's/^pushes: \[\]/stance: {kind: crossed, width_m: 0.2}\npushes: []/' "$base" > "$tmp/stance.yaml"
expect_bad "key 'stance.kind': value 'crossed': expected one of side_by_side, staggered, tandem, angled" "$tmp/stance.yaml"
sed 's/^pushes: \[\]/stance: {kind: staggered, length_m: 2.0, width_m: 0.2, lead: left}\npushes: []/' "$base" > "$tmp/stance2.yaml"
expect_bad "key 'stance.length_m': value '2.0'" "$tmp/stance2.yaml"
expect_bad "cannot open" "$tmp/nonexistent.yaml"
echo "exo_scenario: $n scenarios passed; determinism, criteria and bad-input checks passed"
