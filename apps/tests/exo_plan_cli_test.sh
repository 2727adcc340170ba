#!/usr/bin/env bash
# End-to-end test of the exo_plan command line: JSON Lines in, results out, errors per line,
# the quick look, and argument errors. Usage: exo_plan_cli_test.sh EXO_PLAN MODELS_DIR
set -euo pipefail
plan=$1
models=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. the shipped examples: every line answered, optimal, and consistent with eq. DCMConstraint1
"$plan" --input "$models/examples/plan_problems.jsonl" > "$tmp/out.jsonl"
python3 - "$models/examples/plan_problems.jsonl" "$tmp/out.jsonl" <<'PY' || fail "example results"
import json, math, sys
problems = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
results = [json.loads(l) for l in open(sys.argv[2])]
assert len(results) == len(problems), (len(results), len(problems))
for i, (p, r) in enumerate(zip(problems, results)):
    assert r["line"] == i + 1
    assert r["status"] == "optimal", r
    s, w, t = r["sigma"], p["omega"], p.get("elapsed_s", 0.0)
    assert abs(r["duration_s"] - (t + math.log(s) / w)) < 1e-12
    b = p["bounds"]
    assert b["duration_min_s"] - 1e-9 <= r["duration_s"] <= b["duration_max_s"] + 1e-9
    for k in range(2):
        gamma = p["cop0"][k] + (p["xi0"][k] - p["cop0"][k]) * s - r["cop_T"][k]
        assert abs(gamma - r["gamma_T"][k]) < 1e-12
        assert b["cop_min"][k] - 1e-12 <= r["cop_T"][k] <= b["cop_max"][k] + 1e-12
    assert r["equality_residual"] < 1e-12
# the strong push with w1 runs into the forward reach: the bound is reported
assert "cop_x_max" in results[2]["active_bounds"], results[2]
PY

# 2. a malformed line gets an error object with its line number and the run goes on
{
  sed -n 1p "$models/examples/plan_problems.jsonl"
  echo '{"xi0": [0.1], "cop0": [0, 0]}'
  echo 'not json'
  echo ''
  sed -n 1p "$models/examples/plan_problems.jsonl" | sed 's/"omega": 3.2655/"omega": 3.2655, "colour": 1/'
  sed -n 1p "$models/examples/plan_problems.jsonl" | sed 's/"cop": 10/"cop": -1/'
  sed -n 3p "$models/examples/plan_problems.jsonl"
  sed -n 1p "$models/examples/plan_problems.jsonl" | sed 's/"xi0": \[0.17/"xi0": [1e400/'
  printf '{"xi0": "\xff\xfe"}\n'
  sed -n 1p "$models/examples/plan_problems.jsonl" | sed 's/"omega": 3.2655/"omega": 1000/'
  sed -n 1p "$models/examples/plan_problems.jsonl"
} > "$tmp/mixed.in"
"$plan" --sequence < "$tmp/mixed.in" > "$tmp/mixed.jsonl" 2> "$tmp/mixed.err"
python3 - "$tmp/mixed.jsonl" <<'PY' || fail "malformed lines"
import json, sys
r = [json.loads(l) for l in open(sys.argv[1])]
assert len(r) == 10, r          # the empty line is skipped
assert r[0]["status"] == "optimal"
assert r[1]["line"] == 2 and "xi0" in r[1]["error"], r[1]
assert r[2]["line"] == 3 and "not valid JSON" in r[2]["error"], r[2]
assert r[3]["line"] == 5 and "unknown field 'colour'" in r[3]["error"], r[3]
# a non-positive weight is a problem the solver reports, with the last valid plan kept
assert r[4]["line"] == 6 and r[4]["status"] == "invalid_input_kept_last_plan", r[4]
assert r[4]["input_error"] == "non_positive_weight"
assert r[4]["cop_T"] == r[0]["cop_T"]
assert r[5]["line"] == 7 and r[5]["status"] == "optimal"
# a number beyond a double, invalid UTF-8 and an overflowing sigma are errors of their line only
assert r[6]["line"] == 8 and "error" in r[6], r[6]
assert r[7]["line"] == 9 and "error" in r[7], r[7]
assert r[8]["line"] == 10 and "overflows" in r[8]["error"], r[8]
assert r[9]["line"] == 11 and r[9]["status"] == "optimal", r[9]
PY
grep -q "6 of 11 lines had errors" "$tmp/mixed.err" || fail "error summary on stderr: $(cat "$tmp/mixed.err")"

# 2b. without --sequence every line stands alone: an invalid line falls back to its own nominal
"$plan" < "$tmp/mixed.in" > "$tmp/alone.jsonl" 2> /dev/null
python3 - "$tmp/alone.jsonl" <<'PY' || fail "independent lines"
import json, sys
r = [json.loads(l) for l in open(sys.argv[1])]
assert r[4]["status"] == "invalid_input_used_nominal", r[4]
assert r[4]["cop_T"] == [0.35, -0.09], r[4]
PY

# 2c. past T_max the remaining-time bounds meet and the answer says so
sed -n 1p "$models/examples/plan_problems.jsonl" | sed 's/"duration_max_s": 0.8}}/"duration_max_s": 0.8}, "elapsed_s": 0.9}/' \
  | "$plan" | python3 -c 'import json,sys; r=json.loads(sys.stdin.readline()); assert r.get("overdue") is True and abs(r["duration_s"]-0.9)<1e-9, r' \
  || fail "overdue step"

# 3. the quick look
"$plan" --preset w3 --push-velocity 0.5,0 > "$tmp/quick.json"
python3 - "$tmp/quick.json" <<'PY' || fail "quick look"
import json, sys
q = json.load(open(sys.argv[1]))
assert q["status"] == "optimal" and q["preset"] == "w3"
assert q["swing_leg"] == "right", q
assert q["step_vector_m"][0] > 0.15, q
PY
"$plan" --preset w3 --push-velocity 0,0.4 | python3 -c 'import json,sys; q=json.load(sys.stdin); assert q["swing_leg"]=="left" and q["step_vector_m"][1] > 0.15, q' \
  || fail "lateral quick look"

# 4. argument errors exit 2 with a message
expect_error() {
  local want=$1; shift
  set +e
  "$plan" "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "exit $rc for $*"
  grep -q -- "$want" "$tmp/err" || fail "message for $*: $(cat "$tmp/err")"
}
expect_error "unknown argument '--frobnicate'" --frobnicate
expect_error "unknown weight preset 'w7'" --preset w7 --push-velocity 0.5,0
expect_error "expected VX,VY" --preset w3 --push-velocity fast
expect_error "go together" --preset w3
expect_error "cannot open --input" --input /nonexistent.jsonl
expect_error "cannot open the controller configuration" --config /nonexistent.yaml --preset w3 --push-velocity 0.5,0
echo "exo_plan CLI: all checks passed"
