#!/usr/bin/env bash
# exo_scenario check (issue 21, item 7): a passing, a failing and a malformed scenario in a folder;
# the verdict lines, the summary, the exit code, the run folders, and the JUnit XML read back by a
# parser (each scenario a test case, the failed criteria the failure's message, the run folder
# named). Usage: check_test.sh EXO_SCENARIO MODELS_DIR
set -euo pipefail
run=$(realpath "$1") models=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p "$tmp/sc"
q="$models/scenarios/quiet_standing_60s_exo_zero_torque.yaml"
grep -q "^criteria: {fell: false" "$q" || fail "$q changed its criteria line"
sed 's/^duration_s: .*/duration_s: 4.0/' "$q" > "$tmp/sc/a_stands.yaml"
sed -e 's/^duration_s: .*/duration_s: 4.0/' -e 's/^name: .*/name: quiet_standing_expected_to_fall/' \
    -e 's/^criteria: .*/criteria: {fell: true, min_steps: 1}/' "$q" > "$tmp/sc/b_falls.yaml"
printf 'name: broken\nduration_s: -1\n' > "$tmp/sc/c_broken.yaml"
echo "not a scenario" > "$tmp/sc/notes.txt"

rc=0
(cd "$tmp" && "$run" check sc -j 2 --junit junit/report.xml > out.txt 2> err.txt) || rc=$?
cat "$tmp/out.txt"
[ "$rc" -eq 1 ] || fail "exit $rc with a failing scenario, expected 1"
grep -q "^PASS  quiet_standing_60s_exo_zero_torque (" "$tmp/out.txt" || fail "no PASS line"
grep -q "^FAIL  quiet_standing_expected_to_fall (.*): fell: expected true; steps: 0 < 1 -> reports/check/quiet_standing_expected_to_fall$" "$tmp/out.txt" \
  || fail "no FAIL line naming the criteria and the folder"
grep -q "^ERROR c_broken: sc/c_broken.yaml: key" "$tmp/out.txt" || fail "no ERROR line naming the file and key"
grep -q "^exo_scenario check: 1 of 3 passed, 1 failed, 1 could not run" "$tmp/out.txt" || fail "no summary"
[ -f "$tmp/reports/check/quiet_standing_60s_exo_zero_torque/summary.json" ] || fail "no run folder"
[ -f "$tmp/reports/check/quiet_standing_expected_to_fall/truth.csv" ] || fail "the failing run's logs were not kept"
python3 - "$tmp/junit/report.xml" <<'PY' || fail "JUnit XML"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "testsuites" and root.get("tests") == "3", root.attrib
suite = root.find("testsuite")
assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("3", "1", "1"), suite.attrib
cases = {c.get("name"): c for c in suite.findall("testcase")}
assert set(cases) == {"quiet_standing_60s_exo_zero_torque", "quiet_standing_expected_to_fall", "c_broken"}, cases
ok = cases["quiet_standing_60s_exo_zero_torque"]
assert ok.find("failure") is None and ok.find("error") is None and float(ok.get("time")) > 0
bad = cases["quiet_standing_expected_to_fall"].find("failure")
assert bad.get("message") == "fell: expected true; steps: 0 < 1", bad.attrib
assert "run folder: reports/check/quiet_standing_expected_to_fall" in bad.text, bad.text
assert cases["quiet_standing_expected_to_fall"].get("file") == "sc/b_falls.yaml"
err = cases["c_broken"].find("error")
assert "sc/c_broken.yaml: key" in err.get("message"), err.attrib
print("JUnit: 3 test cases, 1 failure with its criteria and run folder, 1 error")
PY

# all passing: exit 0, --out honoured, a file named directly
rc=0
(cd "$tmp" && "$run" check sc/a_stands.yaml --out runs2 > out2.txt 2>&1) || rc=$?
[ "$rc" -eq 0 ] || fail "exit $rc with one passing scenario"
grep -q "1 of 1 passed, 0 failed, 0 could not run" "$tmp/out2.txt" || fail "summary: $(cat "$tmp/out2.txt")"
[ -f "$tmp/runs2/quiet_standing_60s_exo_zero_torque/summary.json" ] || fail "--out not used"

# bad input: exit 2, named
rc=0; "$run" check "$tmp/nothing_here" > "$tmp/o" 2> "$tmp/e" || rc=$?
[ "$rc" -eq 2 ] && grep -q "nothing_here: no such scenario file or folder" "$tmp/e" || fail "missing input: $rc $(cat "$tmp/e")"
mkdir "$tmp/empty"
rc=0; "$run" check "$tmp/empty" > "$tmp/o" 2> "$tmp/e" || rc=$?
[ "$rc" -eq 2 ] && grep -q "no scenario files" "$tmp/e" || fail "empty folder: $rc $(cat "$tmp/e")"
rc=0; "$run" check > "$tmp/o" 2> "$tmp/e" || rc=$?
[ "$rc" -eq 2 ] && grep -q "scenario files or folders are required" "$tmp/e" || fail "no input: $rc"
echo "check_test: ok"
