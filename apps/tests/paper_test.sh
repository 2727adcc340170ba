#!/usr/bin/env bash
# ctest exo_paper_reproduction: scripts/plot_paper.py on small sweeps and on a hand-made run with
# a known angle, and scripts/reproduce.sh's argument checks (the full reproductions run from
# scripts/reproduce.sh, not in CI).
# usage: paper_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1
models=$2
scripts=$3
source "$(dirname "$0")/test_lib.sh"
need_matplotlib
plot() { /usr/bin/python3 "$scripts/plot_paper.py" "$@" > "$tmp/plot.out" 2>&1 || fail "plot_paper $*: $(tail -5 "$tmp/plot.out")"; }

# 1. weight sets; trajectories and interaction from a small sweep with its logs
"$bin" sweep "$models/sweeps/ci_paper_weights.yaml" --out "$tmp/w" -j 2 2> "$tmp/w.err" || fail "sweep: $(tail -3 "$tmp/w.err")"
"$bin" sweep "$models/sweeps/ci_paper.yaml" --out "$tmp/s" -j 2 2> "$tmp/s.err" || fail "sweep: $(tail -3 "$tmp/s.err")"
plot weights "$tmp/w" "$tmp/weights"
plot assist "$tmp/s" "$tmp/assist"
plot interaction "$tmp/s" "$tmp/interaction"
for f in weights/weights.png weights/weights_top.png weights/weights.csv weights/findings.md \
         assist/assist_trajectories.png assist/assist_torques.png assist/assist.csv \
         assist/assist_trajectories.csv interaction/interaction.png interaction/interaction.csv; do
  [ -s "$tmp/$f" ] || fail "$f not written"
done
python3 - "$tmp" <<'PY' || fail "the numbers of the reports"
import csv, sys
d = sys.argv[1]
w = list(csv.DictReader(open(f"{d}/weights/weights.csv")))
assert len(w) == 2, w
by = {}
for r in w:
    by.setdefault(r["preset"], []).append(r)
# w3 (the paper's choice): shorter steps and longer durations than w1 after a 350 N push
for a in by["w3"]:
    for b in by["w1"]:
        assert float(a["planned_step_length_m"]) < float(b["planned_step_length_m"]) - 0.05, (a, b)
        assert float(a["planned_duration_s"]) > float(b["planned_duration_s"]) + 0.05, (a, b)
x = {r["mode"]: r for r in csv.DictReader(open(f"{d}/interaction/interaction.csv"))}
# the report's effort is the runs' own (whether assistance lowers it is what the full
# reproduction measures: at 550 N, 3 and 5 deg, on the human model of 2026-12-18 it does not,
# 429 against 422 N m s); assistance pushes the knee the way the person does
# (the sum of |muscle torques| dt from the detection over 1 s, or to the fall, from human.csv)
import glob, json, os, statistics
for mode in ("zero_torque", "assist"):
    e = []
    for f in sorted(glob.glob(f"{d}/s/runs/*/summary.json")):
        r = json.load(open(f))
        if r["exo_mode"] != mode:
            continue
        t0 = r["balance_loss_time_s"]
        end = min(t0 + 1.0, r["fall_time_s"] or 1e9)
        rows = list(csv.reader(open(os.path.join(os.path.dirname(f), "human.csv"))))
        cols = [i for i, n in enumerate(rows[0]) if n.startswith("muscle_torque_")]
        total, prev = 0.0, None
        for row in rows[1:]:
            t = float(row[0])
            if t0 <= t <= end:
                if prev is not None:
                    total += sum(abs(float(row[i])) for i in cols) * (t - prev)
                prev = t
        e.append(total)
    assert len(e) == 2 and abs(float(x[mode]["effort_mean_nm_s"]) - statistics.mean(e)) < 0.01, (mode, e, x[mode])
assert float(x["assist"]["agreement_right_knee"]) > 0.5, x
# zero-torque: the exo's torque at the knee a small fraction of what assist applies
assert float(x["zero_torque"]["exo_rms_torque_right_knee_nm"]) < 0.25 * float(x["assist"]["exo_rms_torque_right_knee_nm"]), x
a = {(r["mode"], r["joint"]): r for r in csv.DictReader(open(f"{d}/assist/assist.csv"))}
for j in ("right_hip_flex_ext", "right_knee_flex_ext"):
    za, aa = float(a[("zero_torque", j)]["peak_abs_torque_command_nm"]), float(a[("assist", j)]["peak_abs_torque_command_nm"])
    assert aa > 5 * za and aa > 5.0, (j, za, aa)   # zero-torque commands (almost) nothing
rows = list(csv.DictReader(open(f"{d}/assist/assist_trajectories.csv")))
assert len(rows) == 2 * 2 * 181, len(rows)            # 2 modes x 2 joints x 0.9 s / 5 ms + 1
print("weights, assist, interaction:", {k: v["effort_mean_nm_s"] for k, v in x.items()})
PY
echo "ok 1: weights, assist and interaction reports; w3 plans shorter, slower steps than w1 (350 N); the effort as the runs give it; assist pushes with the knee (550 N)"

# 2. zero-torque angles: the model is left-right symmetric, so the two sides mirror
"$bin" sweep "$models/sweeps/ci_paper_zero_torque.yaml" --out "$tmp/z" -j 2 2> "$tmp/z.err" || fail "sweep: $(tail -3 "$tmp/z.err")"
plot zero_torque "$tmp/z" "$tmp/zt"
[ -s "$tmp/zt/zero_torque.png" ] || fail "zero_torque.png not written"
python3 - "$tmp/zt/zero_torque_steps.csv" <<'PY' || fail "zero_torque_steps.csv"
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["used"] == "1"]
assert len(rows) == 4, rows
for s in ("short", "tall"):
    side = {r["leg"]: float(r["angle_diff_ccw_deg"]) for r in rows if r["subject"] == s}
    out = {r["leg"]: float(r["angle_diff_outward_deg"]) for r in rows if r["subject"] == s}
    assert set(side) == {"left", "right"}, side
    # mirrored, to within what the exo's sensor noise (its draws are not mirrored) and the
    # contact solver leave: 1.25 deg measured on 2026-12-18 (-5.04 / +6.29)
    assert abs(side["left"] + side["right"]) < 2.0, side
    assert abs(out["left"] - out["right"]) < 2.0, out         # the same, outward
    assert 0.0 < abs(side["left"]) < 45.0, side
print("zero-torque angles:", [(r["subject"], r["leg"], r["angle_diff_outward_deg"]) for r in rows])
PY
echo "ok 2: zero-torque step angles of 2 subjects, mirrored left and right"

# 3. a hand-made run of known geometry: the right foot lifts at (0, -0.09) and lands 0.30 m away
# 10 deg to the right of straight ahead; the controller computed 0.35 m straight ahead. Outward
# (to the right for a right step) the landed step is +10 deg off; counter-clockwise -10 deg
mkdir -p "$tmp/known/runs/000000"
echo '{"index": 0, "values": {"case": "k"}, "hash": "x"}' > "$tmp/known/runs/000000/point.json"
python3 - "$tmp/known/runs/000000/summary.json" <<'PY'
import json, math, sys
a = math.radians(-10.0)
landed = [0.30 * math.cos(a), -0.09 + 0.30 * math.sin(a)]
json.dump({"scenario": "known", "fell": False, "pushes": [{"force_n": 600, "direction_deg": 20}],
           "steps": [{"leg": "right", "lift_off_time_s": 3.3, "touchdown_time_s": 3.6,
                      "lifted_from_m": [0.0, -0.09], "landed_position_m": landed}],
           "controller_steps": [{"leg": "right", "lift_off_time_s": 3.05, "touchdown_time_s": 3.28,
                                 "planned_position_m": [0.35, -0.09],
                                 "plan_after_push": {"position_m": [0.35, -0.09 + 0.35 * math.tan(math.radians(5))]}}]},
          open(sys.argv[1], "w"))
PY
plot zero_torque "$tmp/known" "$tmp/known_out"
python3 - "$tmp/known_out/zero_torque_steps.csv" <<'PY' || fail "the angle of the hand-made run"
import csv, sys
(r,) = list(csv.DictReader(open(sys.argv[1])))
assert r["status"] == "ok" and r["used"] == "1", r
assert abs(float(r["angle_diff_outward_deg"]) - 10.0) < 1e-6, r
assert abs(float(r["angle_diff_ccw_deg"]) + 10.0) < 1e-6, r
assert abs(float(r["angle_diff_plan_after_push_outward_deg"]) - 15.0) < 1e-6, r  # plan 5 deg left
assert r["controller_step_ended_before_lift_off"] == "1", r
PY
echo "ok 3: a hand-made step of known angle: +10 deg outward, -10 deg counter-clockwise"

# 4. bad input
set +e
/usr/bin/python3 "$scripts/plot_paper.py" assist "$tmp" "$tmp/x" > /dev/null 2> "$tmp/e1"; r1=$?
/usr/bin/python3 "$scripts/plot_paper.py" bogus "$tmp/s" "$tmp/x" > /dev/null 2> "$tmp/e2"; r2=$?
/usr/bin/python3 "$scripts/plot_paper.py" assist "$tmp/z" "$tmp/x" > /dev/null 2> "$tmp/e3"; r3=$?
EXO_BIN=/nonexistent "$scripts/reproduce.sh" nonsense > /dev/null 2> "$tmp/e4"; r4=$?
set -e
[ $r1 -eq 2 ] && grep -q "not a sweep directory" "$tmp/e1" || fail "not a sweep dir: $r1 $(cat "$tmp/e1")"
[ $r2 -eq 2 ] && grep -q "usage" "$tmp/e2" || fail "unknown name: $r2"
[ $r3 -ne 0 ] && grep -q "keep_logs: true" "$tmp/e3" || fail "no logs: $r3 $(cat "$tmp/e3")"
[ $r4 -eq 2 ] && grep -q "unknown argument 'nonsense'" "$tmp/e4" || fail "reproduce.sh: $r4 $(cat "$tmp/e4")"
echo "ok 4: bad input named"
echo "all paper reproduction tests passed"
