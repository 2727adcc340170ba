#!/usr/bin/env bash
# scripts/plot_grid.py (issue 19, item 6) on grids made for the purpose: it must find every stand
# above a fall in a direction (not monotone) and every mirrored pair that differs, and tell a
# noise-made exception (gone in the grid without the sway) from the model's own (still there), alone
# and with the exoskeleton, and say when there is no run to tell. Usage: grid_report_test.sh
# SCRIPTS_DIR
set -euo pipefail
scripts=$1
source "$(dirname "$0")/test_lib.sh"
need_matplotlib

# two grids as exo_scenario sweep leaves them (runs/NNNNNN/point.json + summary.json); a run
# falls at and above its direction's threshold, but for the exceptions planted here:
#   h1 none 0 deg 400 N stands above the fall at 300 N (in the grid with sway only: the sway's draw)
#   h1 none 90 deg 500 N stands above the fall at 300 N (also without the sway: the model's own;
#       and 90/270 at 500 N then differ, a mirrored exception)
#   h1 zero_torque 45 deg 350 N stands above the fall at 300 N (with sway only: the sway's draw)
#   h1 zero_torque 135 deg 400 N likewise, also without the sway (the model's own with the exo)
#   h1 assist 180 deg 450 N likewise; no assist runs without the sway (nothing to tell it by)
/usr/bin/python3 - "$tmp" <<'PY'
import json, os, sys
root = sys.argv[1]
def grid(name, modes, planted):
    n = 0
    for mode in modes:
        for d in [0, 45, 90, 135, 180, 225, 270, 315]:
            for f in [200, 250, 300, 350, 400, 450, 500]:
                fell = f >= 300 and (mode, d, f) not in planted
                run = os.path.join(root, name, "runs", "%06d" % n)
                os.makedirs(run)
                json.dump({"values": {"case": "h1", "exo.mode": mode, "push.direction_deg": d,
                                      "push.force_n": f}}, open(os.path.join(run, "point.json"), "w"))
                json.dump({"exo_mode": mode, "fell": fell, "steps": [{}] * (f // 200),
                           "pushes": [{"direction_deg": d, "force_n": f}]},
                          open(os.path.join(run, "summary.json"), "w"))
                n += 1
grid("sway", ["none", "zero_torque", "assist"],
     {("none", 0, 400), ("none", 90, 500), ("zero_torque", 45, 350), ("zero_torque", 135, 400),
      ("assist", 180, 450)})
grid("quiet", ["none", "zero_torque"], {("none", 90, 500), ("zero_torque", 135, 400)})
PY
/usr/bin/python3 "$scripts/plot_grid.py" "$tmp/sway" "$tmp/quiet" "$tmp/out" > /dev/null || fail "plot_grid"
for f in findings.md grid.png grid.csv exceptions.csv; do [ -s "$tmp/out/$f" ] || fail "no $f"; done
/usr/bin/python3 - "$tmp/out" <<'PY' || fail "report contents"
import csv, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "exceptions.csv"))))
got = {(r["kind"], r["mode"], float(r["direction_deg"]), float(r["force_n"])): r["cause"] for r in rows}
own, own_exo = "still there (the model's own)", "still there (the model's own with the exoskeleton)"
want = {("monotone", "none", 0.0, 400.0): "gone (the sway's draw)",
        ("monotone", "none", 90.0, 500.0): own,
        ("monotone", "zero_torque", 45.0, 350.0): "gone (the sway's draw)",
        ("monotone", "zero_torque", 135.0, 400.0): own_exo,
        ("monotone", "assist", 180.0, 450.0): "with the exoskeleton (no run without the sway to tell)",
        ("mirror", "none", 90.0, 500.0): own,
        ("mirror", "zero_torque", 45.0, 350.0): "gone (the sway's draw)",
        ("mirror", "zero_torque", 135.0, 400.0): own_exo}
assert set(got) == set(want), sorted(got)
for k, c in want.items():
    assert c in got[k], (k, got[k])
assert "within 50 N" in got[("monotone", "zero_torque", 45.0, 350.0)], got
assert "away from the threshold" in got[("monotone", "none", 90.0, 500.0)], got
text = open(os.path.join(d, "findings.md")).read()
assert "19 of 24" in text and "5 runs stand above a fall" in text, text
assert "60 of 63 mirrored pairs" in text, text
assert len(list(csv.DictReader(open(os.path.join(d, "grid.csv"))))) == 168
print("grid report: %d exceptions found, each with its cause" % len(rows))
PY
echo "grid_report_test: ok"
