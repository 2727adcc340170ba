#!/usr/bin/env bash
# The virtual human's validation report on small sweeps (models/sweeps/ci_human_*.yaml):
# scripts/plot_human.py writes every yardstick's figure and CSV and findings.md, with the numbers
# the sweeps measured. Usage: human_report_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
run=$1
models=$2
scripts=$3
source "$(dirname "$0")/test_lib.sh"
need_matplotlib

"$run" sweep "$models/sweeps/ci_human_quiet.yaml" --out "$tmp/quiet" -j 2 > /dev/null || fail "quiet sweep"
"$run" sweep "$models/sweeps/ci_human_pushes.yaml" --out "$tmp/pushes" -j 2 > /dev/null || fail "push sweep"
/usr/bin/python3 "$scripts/plot_human.py" "$tmp/quiet" "$tmp/pushes" "$tmp/report" || fail "plot_human"
for f in findings.md y1_quiet.png y1_quiet.csv y3_base_of_support.png y3_base_of_support.csv \
         y4_placement.png y4_placement.csv y5_step_length.png y5_step_length.csv y6_foot_off.png \
         y6_foot_off.csv y8_steps.png y8_steps.csv y9_capture.png y9_capture.csv; do
  [ -s "$tmp/report/$f" ] || fail "no $f"
done
python3 - "$tmp/report" <<'PY' || fail "report contents"
import csv, os, sys
d = sys.argv[1]
text = open(os.path.join(d, "findings.md")).read()
for y in ["Y1, Y2", "Y3", "Y4", "Y5", "Y6", "Y8", "Y9"]:
    assert "## " + y in text, y
quiet = list(csv.DictReader(open(os.path.join(d, "y1_quiet.csv"))))
assert {r["stance"] for r in quiet} == {"side_by_side", "tandem"}, quiet
for r in quiet:
    assert r["fell"] == "0", r
    assert float(r["least_foot_share"]) > 0.15, r
# Winter 1996: side by side, the ankles carry the AP sway (the loads do not move the CoP fore and aft)
side = next(r for r in quiet if r["stance"] == "side_by_side")
assert float(side["ankle_x_rms_m"]) > 5 * float(side["load_x_rms_m"]), side
# the impaired user steps later than the healthy one (its reaction delay is 0.25 s, not 0.06 s)
off = list(csv.DictReader(open(os.path.join(d, "y6_foot_off.csv"))))
mean = lambda c: sum(float(r["foot_off_s"]) for r in off if r["case"] == c) / max(1, sum(1 for r in off if r["case"] == c))
assert mean("impaired") > mean("healthy") + 0.1, (mean("impaired"), mean("healthy"))
assert 0.2 < mean("healthy") < 0.5, mean("healthy")
print("human report: %d quiet stances, healthy foot-off %.0f ms, impaired %.0f ms"
      % (len(quiet), 1000 * mean("healthy"), 1000 * mean("impaired")))
PY
echo "human_report_test: ok"
