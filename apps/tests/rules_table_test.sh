#!/usr/bin/env bash
# scripts/rules_table.py on a small sweep of the controller's rules (issue 20): a 350 N push to the
# left (90 deg) on the default user in assist, with the paper's controller and the default. What
# the table must show: the paper's first recovery step is the far (right) leg, chosen at the
# detection; the default assists the person's step from its lift-off, and plans it toward the
# push; the DCM error at the detection is reported. And bad input is named.
# Usage: rules_table_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
run=$1 models=$(realpath "$2") scripts=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$tmp/rules.yaml" <<YAML
name: rules_small
base: $models/scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 6.0, push.direction_deg: 90, push.force_n: 350}
cases:
  paper: {exo.controller: paper}
  default: {exo.controller: default}
parameters:
  seed: [1]
YAML
"$run" sweep "$tmp/rules.yaml" --out "$tmp/sweep" -j 2 > /dev/null
python3 "$scripts/rules_table.py" "$tmp/sweep" --csv "$tmp/rows.csv" > "$tmp/table.md"
cat "$tmp/table.md"
python3 - "$tmp/table.md" "$tmp/rows.csv" <<'PY' || fail "the rules' table"
import csv, sys
lines = open(sys.argv[1]).read().splitlines()
assert lines[0].startswith("| case | runs | detection (ms) |"), lines[0]
table = {l.split("|")[1].strip(): [c.strip() for c in l.split("|")[2:-1]] for l in lines[2:]}
assert set(table) == {"paper", "default"}, table
rows = {r["case"]: r for r in csv.DictReader(open(sys.argv[2]))}
p, d = rows["paper"], rows["default"]
assert p["side"] == "left" and p["first_leg"] == "right", p  # the far leg, at the detection
assert table["paper"][3] == "0 of 1", table["paper"]
assert 0.02 < float(p["detection_s"]) < 0.1 and 0 < float(p["dcm_error_at_detection_m"]) < 0.2, p
assert int(d["person_steps"]) >= 1 and int(d["assisted"]) >= 1, d  # the person's step, assisted
assert d["first_assisted_toward"] == "True", d
assert int(d["assisted"]) >= int(p["assisted"]), (p, d)
assert int(d["no_lift_off"]) < int(p["no_lift_off"]), (p, d)
print("rules table: paper's first step the right leg for a push to the left; the default assisted "
      "%s of %s of the person's steps (the paper's %s)" % (d["assisted"], d["person_steps"], p["assisted"]))
PY

# --legs: the person's first step is the far leg, landed on its own side (a 350 N push is below
# the crossover), and the default plans it toward the push
python3 "$scripts/rules_table.py" "$tmp/sweep" --legs > "$tmp/legs.md"
cat "$tmp/legs.md"
grep -Eq '^\| default \| - \| 90 \| mt[0-9]+ \|$' "$tmp/legs.md" || fail "the --legs grid"

# bad input: not a sweep, a sweep without finished runs
out=$(python3 "$scripts/rules_table.py" "$tmp/none" 2>&1) && fail "a missing folder was accepted"
grep -q "is not a sweep folder" <<< "$out" || fail "missing folder: $out"
mkdir -p "$tmp/empty/runs"
out=$(python3 "$scripts/rules_table.py" "$tmp/empty" 2>&1) && fail "an empty sweep was accepted"
grep -q "no finished runs" <<< "$out" || fail "empty sweep: $out"
echo "rules_table_test: ok"
