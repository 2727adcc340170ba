#!/usr/bin/env bash
# The main job, scripts/run.sh, on programs already built: both default runs go through the three
# DDS processes, each gets its summary, logs and the four plots, the report has the comparison,
# the verdict lines say who fell and when; a missing scenario file exits 2; Ctrl-C stops every process;
# --hil: bench HIL with the drive emulated, its drives.csv, drives.png and candump logs.
# Usage: run_sh_test.sh BIN_DIR SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export EXO_BIN=$bin EXO_REPORTS=$tmp/reports EXO_DDS_DOMAIN=$((120 + ($$ + 45) % 90))
"$src/scripts/run.sh" > "$tmp/out.txt" 2> "$tmp/err.txt" || { cat "$tmp/out.txt" "$tmp/err.txt"; fail "run.sh exit $?"; }
cat "$tmp/out.txt"
report=$(sed -n 's/^report: //p' "$tmp/out.txt")
[ -d "$report" ] || fail "no report folder printed"
grep -q "forward_right_push_470n_weak_exo_zero_torque_falls *zero_torque *FELL .*criteria pass" "$tmp/out.txt" || fail "zero-torque verdict"
grep -q "forward_right_push_470n_weak_exo_assist_recovers *assist *recovered .*criteria pass" "$tmp/out.txt" || fail "assist verdict"
for run in forward_right_push_470n_weak_exo_zero_torque_falls forward_right_push_470n_weak_exo_assist_recovers; do
  for f in summary.json truth.csv exo.csv cuffs.csv controller.csv; do [ -s "$report/$run/$f" ] || fail "$run/$f missing"; done
  for f in top_view joint_angles exo_torques interaction; do
    [ "$(stat -c %s "$report/$run/$f.png")" -gt 20000 ] || fail "$run/$f.png missing or empty"
  done
done
[ "$(stat -c %s "$report/compare.png")" -gt 20000 ] || fail "compare.png"
# the animations (their content: exo_run_animation), where ffmpeg is installed
if command -v ffmpeg > /dev/null; then
  for run in forward_right_push_470n_weak_exo_zero_torque_falls forward_right_push_470n_weak_exo_assist_recovers; do
    [ "$(stat -c %s "$report/$run/animation.mp4")" -gt 20000 ] || fail "$run/animation.mp4 missing or empty"
  done
  [ "$(stat -c %s "$report/compare.mp4")" -gt 20000 ] || fail "compare.mp4"
fi
# bench HIL: --hil with the example joint map (on a port of this run, the TPDO timeout kept out of
# a stall of this shared host), the drive emulated
sed -e "s/udp:47100/udp:$((47600 + $$ % 300))/" -e "s/pdo_timeout_cycles: 10 /pdo_timeout_cycles: 50 /" \
  "$src/models/hil/bench_right_knee.yaml" > "$tmp/bench.yaml"
"$src/scripts/run.sh" --hil "$tmp/bench.yaml" > "$tmp/hil.txt" 2> "$tmp/hil_err.txt" \
  || { cat "$tmp/hil.txt" "$tmp/hil_err.txt"; fail "run.sh --hil exit $?"; }
cat "$tmp/hil.txt"
grep -q "bench HIL (.*drives emulated by exo_drive_emu).*real time" "$tmp/hil.txt" || fail "--hil: header"
grep -q "forward_push_200n_exo_assist *assist *recovered .*criteria pass" "$tmp/hil.txt" || fail "--hil: verdict"
grep -q "drive right_knee_flex_ext (bus bench, node 1): operational" "$tmp/hil.txt" || fail "--hil: drive line"
hrun=$(sed -n 's/^report: //p' "$tmp/hil.txt")/forward_push_200n_exo_assist
for f in drives.csv can.log can_drive.log exo_drive_emu.log; do [ -s "$hrun/$f" ] || fail "--hil: $f missing"; done
[ "$(stat -c %s "$hrun/drives.png")" -gt 20000 ] || fail "--hil: drives.png missing or empty"
rc=0; "$src/scripts/run.sh" --real-drive > /dev/null 2> "$tmp/err4.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "\-\-real-drive is for --hil" "$tmp/err4.txt" || fail "--real-drive alone: exit $rc"
rc=0; "$src/scripts/run.sh" --hil "$tmp/none.yaml" > /dev/null 2> "$tmp/err5.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "none.yaml: no such joint map" "$tmp/err5.txt" || fail "--hil missing map: exit $rc"
rc=0; "$src/scripts/run.sh" "$tmp/nope.yaml" > /dev/null 2> "$tmp/err2.txt" || rc=$?
[ "$rc" -eq 2 ] && grep -q "nope.yaml: no such scenario file" "$tmp/err2.txt" || fail "missing scenario: exit $rc"
# Ctrl-C (SIGINT to the script) mid-run: every process it started is gone
# (through timeout: a background job of a script would ignore SIGINT)
rc=0
timeout -s INT --preserve-status 3 "$src/scripts/run.sh" "$src/models/scenarios/quiet_standing_exo_zero_torque.yaml" > /dev/null 2> "$tmp/err3.txt" || rc=$?
[ "$rc" -eq 130 ] || fail "Ctrl-C: exit $rc, expected 130"
grep -q "interrupted; the logs so far are in" "$tmp/err3.txt" || fail "Ctrl-C: no message"
sleep 1
if pgrep -f "exo_(sim|controller|record) .*quiet_standing_exo_zero_torque" > /dev/null; then fail "Ctrl-C left processes running"; fi
echo "run.sh: ok"
