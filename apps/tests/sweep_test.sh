#!/usr/bin/env bash
# exo_scenario sweep / merge / capture on a fresh clone: a small grid run with -j 2 (every run's
# summary and Eurobench files, no CSV logs), resumed without running anything again and after a
# run was lost, split into 2 shards and merged (the same results as in one go: deterministic),
# refused when the spec changed, bad specs; a small capturability map, resumed, and its plot.
# Usage: sweep_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1 models=$(cd "$2" && pwd) scripts=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
spec=$models/sweeps/ci_small.yaml

# 1. the grid, 2 at a time
"$bin" sweep "$spec" --out "$tmp/a" -j 2 2> "$tmp/a.err" || fail "sweep exit $?: $(cat "$tmp/a.err")"
[ "$(wc -l < "$tmp/a/results.csv")" -eq 5 ] || fail "results.csv: $(cat "$tmp/a/results.csv")"
python3 - "$tmp/a/results.csv" <<'PY' || fail "sweep results"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [r["status"] for r in rows] == ["ok"] * 4, rows
by = {(r["push.force_n"], r["exo.mode"]): r for r in rows}
# physics: a push twice as strong moves the CoM further; assist does positive work, zero torque
# next to none; the controller detects every push after its calibration
for mode in ("zero_torque", "assist"):
    assert float(by[("300", mode)]["max_com_drift_m"]) > 1.5 * float(by[("150", mode)]["max_com_drift_m"])
for f in ("150", "300"):
    assert float(by[(f, "assist")]["exo_positive_work_j"]) > 20 * float(by[(f, "zero_torque")]["exo_positive_work_j"])
assert all(r["balance_loss_time_s"] != "" for r in rows)
PY
for f in summary.json point.json run_info.json eurobench/pi_step_length.yaml eurobench/pi_number_of_steps.yaml; do
  [ -s "$tmp/a/runs/000003/$f" ] || fail "run 3 has no $f"
done
[ ! -e "$tmp/a/runs/000003/truth.csv" ] || fail "CSV logs kept without keep_logs"
grep -q "type: 'scalar'" "$tmp/a/runs/000003/eurobench/pi_number_of_steps.yaml" || fail "Eurobench scalar"
echo "ok 1: a 4-run grid with -j 2: results.csv, summaries and Eurobench files"

# 2. resume: nothing runs again; a lost run (and a half-written one) is run again
"$bin" sweep "$spec" --out "$tmp/a" -j 2 2> "$tmp/b.err"
grep -q "4 done before, 0 to run" "$tmp/b.err" || fail "resume: $(cat "$tmp/b.err")"
rm -rf "$tmp/a/runs/000002"; mkdir -p "$tmp/a/runs/000002.tmp"; cp "$tmp/a/results.csv" "$tmp/full.csv"
"$bin" sweep "$spec" --out "$tmp/a" -j 2 2> "$tmp/c.err"
grep -q "3 done before, 1 to run" "$tmp/c.err" || fail "resume after a loss: $(cat "$tmp/c.err")"
cmp -s "$tmp/a/results.csv" "$tmp/full.csv" || fail "the run again differs: $(diff "$tmp/a/results.csv" "$tmp/full.csv")"
echo "ok 2: resumed: nothing run again; a lost run run again, the same numbers"

# 3. shards and merge
"$bin" sweep "$spec" --out "$tmp/s0" --shard 0/2 -j 1 2> /dev/null
rc=0; "$bin" merge --out "$tmp/m.csv" "$tmp/s0" 2> "$tmp/m.err" || rc=$?
[ "$rc" -eq 1 ] && grep -q "2 runs missing: 1, 3" "$tmp/m.err" || fail "merge of one shard: exit $rc $(cat "$tmp/m.err")"
"$bin" sweep "$spec" --out "$tmp/s1" --shard 1/2 -j 1 2> /dev/null
"$bin" merge --out "$tmp/m.csv" "$tmp/s0" "$tmp/s1" 2> "$tmp/m.err" || fail "merge: $(cat "$tmp/m.err")"
cmp -s "$tmp/m.csv" "$tmp/full.csv" || fail "shards merged differ from one run: $(diff "$tmp/m.csv" "$tmp/full.csv")"
echo "ok 3: shards 0/2 and 1/2 merged = the sweep in one go (one shard alone: exit 1, missing named)"

# 4. bad input: exit 2 and a message
expect2() {  # expect2 "message" args...
  local msg=$1; shift
  local rc=0
  "$bin" "$@" > /dev/null 2> "$tmp/bad.err" || rc=$?
  [ "$rc" -eq 2 ] || fail "'$*' exited $rc, expected 2"
  grep -qF -- "$msg" "$tmp/bad.err" || fail "'$*': no message '$msg': $(cat "$tmp/bad.err")"
}
sed 's/\[150, 300\]/[150, 301]/' "$spec" > "$tmp/changed.yaml"
sed -i "s|base: ../scenarios|base: $models/scenarios|" "$tmp/changed.yaml"
expect2 "holds the runs of another sweep" sweep "$tmp/changed.yaml" --out "$tmp/a"
expect2 "merge: $tmp/changed.yaml: no sweep.json" merge --out "$tmp/x.csv" "$tmp/changed.yaml"
printf 'name: bad\nbase: %s/scenarios/forward_push_200n_exo_assist.yaml\nparameters: {human.mass_kg: [70, 500]}\n' "$models" > "$tmp/bad.yaml"
expect2 "key 'human.mass_kg': value '500': expected a number in [25, 200]" sweep "$tmp/bad.yaml" --out "$tmp/bad"
expect2 "--shard I: '2': expected an integer in [0, 1]" sweep "$spec" --out "$tmp/bad" --shard 2/2
expect2 "--out is required" sweep "$spec"
echo "ok 4: bad input exits 2 with a message"

# 5. a capturability map, resumed, plotted
cap=$models/sweeps/ci_capture.yaml
"$bin" capture "$cap" --out "$tmp/cap" -j 2 2> "$tmp/cap.err" || fail "capture exit $?: $(tail -3 "$tmp/cap.err")"
python3 - "$tmp/cap/capture.csv" <<'PY' || fail "capture.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 8, rows
for r in rows:
    assert r["error"] == "" and r["runs"] == "3", r
    lo, hi = float(r["max_recovered_impulse_ns"]), float(r["fell_at_impulse_ns"])
    assert 0 <= lo < hi <= 60 and hi - lo == 15, r   # two halvings of [0, 60] after the top
m = {(r["user"], r["condition"], r["direction_deg"]): float(r["max_recovered_impulse_ns"]) for r in rows}
# the impaired user recovers from no more than the default one
for c in ("none", "assist"):
    for d in ("0", "90"):
        assert m[("impaired", c, d)] <= m[("default", c, d)], (c, d, m)
PY
"$bin" capture "$cap" --out "$tmp/cap" -j 2 2> "$tmp/cap2.err"
grep -q "24 runs (24 resumed, 0 failed)" "$tmp/cap2.err" || fail "capture resume: $(tail -1 "$tmp/cap2.err")"
if /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
  /usr/bin/python3 "$scripts/plot_capture.py" "$tmp/cap" > /dev/null || fail "plot_capture.py"
  [ -s "$tmp/cap/capture_map.png" ] && [ "$(wc -l < "$tmp/cap/capture_bound.csv")" -eq 9 ] || fail "no map or bound"
  # another map beside it (--with): its conditions get the name appended
  cp -r "$tmp/cap" "$tmp/cap_other"
  /usr/bin/python3 "$scripts/plot_capture.py" "$tmp/cap" --with "$tmp/cap_other" other > /dev/null ||
    fail "plot_capture.py --with"
  [ "$(wc -l < "$tmp/cap/capture_bound.csv")" -eq 17 ] && grep -q ",assist_other," "$tmp/cap/capture_bound.csv" ||
    fail "--with: $(cat "$tmp/cap/capture_bound.csv")"
  /usr/bin/python3 "$scripts/plot_capture.py" "$tmp/cap" --with "$tmp/cap_other" 2> /dev/null &&
    fail "--with without a name must be refused"
  plotted="capture_map.png and capture_bound.csv written"
else
  plotted="plot skipped: no matplotlib for /usr/bin/python3"
fi
echo "ok 5: capturability map of 24 runs, resumed without running again; $plotted"
echo "all sweep tests passed"
