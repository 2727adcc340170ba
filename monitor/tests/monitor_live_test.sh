#!/usr/bin/env bash
# exo_monitor against a real-time loop (exo_sim and exo_controller on DDS over loopback), with the
# official clients in Node.js:
#   browser   the dashboard in Debian's chromium (playwright-core): loads, receives batched data,
#             a push from the page reaches the simulator (its log and sim/truth), the page follows
#             a restarted simulator; the monitor started first, its --csv and --mcap hold both
#             runs; a screenshot is kept in ARTIFACTS/dashboard.png
#   foxglove  the Foxglove bridge with @foxglove/ws-protocol, started after the loop: channels,
#             subscribe, CDR messages decoded with the advertised schema, the 3D panel's frames
#             and scene against @foxglove/schemas and the served URDFs, statuses for bad requests
#   3d        the dashboard's 3D view (three.js, WebGL through SwiftShader): it draws, and changes
#             between two moments of a push, live (a push from the page) and in replay
#             (exo_monitor --replay of an exo_scenario run: the slider, play at 2x); a folder
#             without poses is refused naming the file; the live run's MCAP recording replayed
#             (exo_monitor --replay FILE.mcap), a file that is not MCAP refused; screenshots in
#             ARTIFACTS/
#   bad_input malformed WebSocket frames and HTTP, oversized messages, unknown subscription ids,
#             bad pushes and a client that never reads: the monitor keeps serving and the loop
#             keeps its timing
# Usage: monitor_live_test.sh MODE BUILD_DIR NODE_DIR MODELS_DIR ARTIFACTS_DIR
# Exit 77 (skipped) without Node.js, the npm packages, or (browser) Debian's chromium.
set -euo pipefail
mode=$1 build=$2 node_dir=$3 models=$4 artifacts=$5
command -v node > /dev/null || { echo "skip: no Node.js"; exit 77; }
[ -d "$node_dir/node_modules/@foxglove/ws-protocol" ] || { echo "skip: npm ci in $node_dir first (scripts/setup.sh)"; exit 77; }
if { [ "$mode" = browser ] || [ "$mode" = 3d ]; } && [ ! -x /usr/bin/chromium ]; then echo "skip: no /usr/bin/chromium (scripts/setup.sh)"; exit 77; fi
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  # the processes' logs stay beside the screenshot, as artifacts of the test
  cp "$tmp"/*.err "$tmp"/*.out "$artifacts/" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL ($mode): $*" >&2
  for f in "$tmp"/*.err; do [ -f "$f" ] && { echo "--- $f" >&2; tail -8 "$f" >&2; }; done
  exit 1
}
export EXO_DDS_DOMAIN=$((20 + ($$ % 90)))
rt=()
if chrt -f 1 true 2>/dev/null; then rt=(--rt-priority 20); fi
standing=$models/scenarios/quiet_standing_exo_zero_torque.yaml
mkdir -p "$artifacts"

start_monitor() {
  "$build/bin/exo_monitor" --port 0 --foxglove-port 0 "$@" 2> "$tmp/mon.err" & mon=$!; pids+=($mon)
  for _ in $(seq 100); do
    grep -q "Foxglove bridge at" "$tmp/mon.err" && break
    sleep 0.1
  done
  http=$(sed -n 's|.*dashboard at http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$tmp/mon.err")
  fox=$(sed -n 's|.*Foxglove bridge at ws://127.0.0.1:\([0-9]*\) .*|\1|p' "$tmp/mon.err")
  token=$(sed -n 's|.*dashboard at http://127.0.0.1:[0-9]*/?token=\([0-9a-f]*\) .*|\1|p' "$tmp/mon.err")
  [ -n "$http" ] && [ -n "$fox" ] && [ -n "$token" ] || fail "exo_monitor did not start"
}
# run N: controller and simulator in real time for S seconds (in the background: $sim)
start_loop() {
  local n=$1 s=$2
  shift 2
  "$build/bin/exo_controller" --hardware dds --scenario "$standing" --realtime --exit-with-sim "${rt[@]}" 2> "$tmp/ctl$n.err" & pids+=($!)
  "$build/bin/exo_sim" --scenario "$standing" --realtime --wait-controller --duration-s "$s" "${rt[@]}" "$@" 2> "$tmp/sim$n.err" & sim=$!; pids+=($sim)
}
stop_monitor() {
  kill -INT "$mon"
  local rc=0; wait "$mon" || rc=$?
  [ "$rc" -eq 0 ] || fail "exo_monitor exit $rc after Ctrl-C"
}

case "$mode" in
3d)
  start_monitor --mcap "$tmp/live.mcap"
  start_loop 1 0 --wait-recorder
  rc=0; timeout 120 node "$node_dir/scene3d.mjs" live "http://127.0.0.1:$http/?token=$token" "$artifacts/live.png" > "$tmp/live.out" 2>&1 || rc=$?
  cat "$tmp/live.out"
  kill -INT "$sim"; wait "$sim" || true
  stop_monitor
  [ "$rc" -eq 0 ] || fail "the live 3D view"
  # the live run's MCAP recording, replayed
  start_monitor --replay "$tmp/live.mcap"
  rc=0; timeout 120 node "$node_dir/scene3d.mjs" mcap "http://127.0.0.1:$http/?token=$token" "$artifacts/replay_mcap.png" > "$tmp/mcap.out" 2>&1 || rc=$?
  cat "$tmp/mcap.out"
  stop_monitor
  [ "$rc" -eq 0 ] || fail "the replayed MCAP recording"
  # a recording cut short (a monitor killed before it wrote the summary): read from its start,
  # up to its last whole chunk
  head -c $(($(stat -c %s "$tmp/live.mcap") * 85 / 100)) "$tmp/live.mcap" > "$tmp/cut.mcap"
  start_monitor --replay "$tmp/cut.mcap"
  rc=0; MCAP_NAME=cut.mcap timeout 120 node "$node_dir/scene3d.mjs" mcap "http://127.0.0.1:$http/?token=$token" "$artifacts/replay_cut.png" > "$tmp/cut.out" 2>&1 || rc=$?
  cat "$tmp/cut.out"
  stop_monitor
  [ "$rc" -eq 0 ] || fail "the replayed MCAP recording cut short"
  full=$(sed -n 's/.*": \([0-9]*\) poses,.*/\1/p' "$tmp/mcap.out") cut=$(sed -n 's/.*": \([0-9]*\) poses,.*/\1/p' "$tmp/cut.out")
  [ -n "$full" ] && [ -n "$cut" ] && [ "$cut" -gt 0 ] && [ "$cut" -lt "$full" ] || fail "the cut recording: $cut poses of the full one's $full"
  echo "ok: the recording cut at 85 % replays its first $cut of $full pose samples"
  echo "not mcap" > "$tmp/bad.mcap"
  rc=0; "$build/bin/exo_monitor" --port 0 --foxglove-port 0 --replay "$tmp/bad.mcap" 2> "$tmp/bad.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "bad.mcap: not an MCAP file" "$tmp/bad.err" || fail "--replay of a file that is not MCAP: exit $rc, $(cat "$tmp/bad.err")"
  # replay: a 5 s run of the 400 N push on the impaired user with assistance
  sed 's/^duration_s: .*/duration_s: 5.0/' "$models/scenarios/forward_push_400n_impaired_exo_assist_falls.yaml" > "$tmp/run.yaml"
  "$build/bin/exo_scenario" run "$tmp/run.yaml" --out "$tmp/run" > /dev/null || true  # its criteria are not the point
  start_monitor --replay "$tmp/run/"  # (a trailing separator, as a shell completes a folder)
  rc=0; timeout 120 node "$node_dir/scene3d.mjs" replay "http://127.0.0.1:$http/?token=$token" "$artifacts/replay.png" > "$tmp/replay.out" 2>&1 || rc=$?
  cat "$tmp/replay.out"
  stop_monitor
  [ "$rc" -eq 0 ] || fail "the replayed 3D view"
  mkdir -p "$tmp/old" && cp "$tmp/run/summary.json" "$tmp/old/"
  rc=0; "$build/bin/exo_monitor" --port 0 --foxglove-port 0 --replay "$tmp/old" 2> "$tmp/old.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "old: no poses.csv" "$tmp/old.err" || fail "--replay of a folder without poses: exit $rc, $(cat "$tmp/old.err")"
  echo "ok: the 3D view live and replayed; --replay of a folder without poses refused"
  ;;
browser)
  start_monitor --csv "$tmp/csv" --mcap "$tmp/mon.mcap"
  # until Ctrl-C: once the page has pushed and taken its screenshot. --wait-recorder: the run
  # starts once the monitor is matched; without it the monitor, started first, missed the first
  # 0.85-0.96 s of a run in 5 of 34 tries here (discovery of the new participant), with it 0 of 10
  start_loop 1 0 --wait-recorder
  node "$node_dir/browser.mjs" "http://127.0.0.1:$http/?token=$token" "$artifacts/dashboard.png" > "$tmp/browser.out" 2>&1 & page=$!; pids+=($page)
  for _ in $(seq 900); do
    grep -q "^screenshot" "$tmp/browser.out" && break
    kill -0 "$page" 2>/dev/null || break
    sleep 0.1
  done
  kill -INT "$sim"
  wait "$sim" || fail "run 1: exo_sim exit $? after Ctrl-C"
  sleep 1
  start_loop 2 5 --wait-recorder
  rc=0; wait "$page" || rc=$?
  cat "$tmp/browser.out"
  [ "$rc" -eq 0 ] || fail "the browser test failed"
  wait "$sim" || fail "run 2: exo_sim exit $?"
  sleep 0.5
  stop_monitor
  id=$(sed -n 's/^push_id \([0-9]*\)$/\1/p' "$tmp/browser.out")
  grep -q "exo_sim: push $id: 180 N at 0 deg for 0.150 s" "$tmp/sim1.err" || fail "the simulator did not take push $id"
  echo "ok: the simulator took push $id from the page: $(grep "exo_sim: push $id" "$tmp/sim1.err")"
  [ -s "$artifacts/dashboard.png" ] || fail "no screenshot"
  # the monitor's recordings hold both runs
  for r in run_001 run_002; do
    [ -s "$tmp/csv/$r/summary.json" ] && [ "$(wc -l < "$tmp/csv/$r/truth.csv")" -gt 2000 ] || fail "--csv: $r missing or short"
  done
  python3 - "$tmp/csv/run_001/truth.csv" <<'PY' || fail "--csv: the push is not in run 1's truth.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
peak = max(float(r["push_force_x_n"]) for r in rows)
assert 170.0 < peak <= 180.5, peak
print(f"ok: --csv run_001/truth.csv: {len(rows)} ticks, push force peak {peak:.1f} N")
PY
  TICKS_OF=sim/truth node "$node_dir/read_mcap.mjs" "$tmp/mon.mcap" > "$tmp/mcap.out" || { cat "$tmp/mcap.out"; fail "--mcap: the official reader refused the file"; }
  # every topic; each run's truth samples from within 0.5 s of its start (discovery) to within
  # 20 ticks of the last one published, and (best-effort readers
  # on a busy host) at least 98 % of the ticks between the first and the last, as the monitor
  # counted them
  python3 - "$tmp/mcap.out" "$(sed -n 's/^exo_sim: \([0-9]*\) ticks.*/\1/p' "$tmp/sim1.err")" \
            "$(sed -n 's/^exo_sim: \([0-9]*\) ticks.*/\1/p' "$tmp/sim2.err")" <<'PY' || fail "--mcap: topics or counts"
import json, re, sys
text = open(sys.argv[1]).read()
counts = json.loads(re.search(r"topics (\{.*?\}), schemas", text).group(1))
runs = json.loads(re.search(r"ticks of sim/truth: (\[.*\])", text).group(1))
published = [int(n) for n in sys.argv[2:]]
for t in ["exo/sensors", "exo/command", "exo/status", "sim/truth", "sim/timing", "exo/timing", "sim/perturbation", "sim/poses", "sim/frames", "sim/scene"]:
    assert counts.get(t, 0) > 0, f"{t} missing from the MCAP file"
assert counts["sim/perturbation"] == 1, counts
# Foxglove's frames and scene: one of each per sim/poses sample
assert counts["sim/frames"] == counts["sim/scene"] == counts["sim/poses"], counts
assert len(runs) == 2, f"truth ticks {runs}: expected two runs"
for (first, last, n), pub in zip(runs, published):
    assert pub - 20 <= last <= pub and n >= 0.98 * (last - first + 1) and first <= 500, f"run ticks {first}..{last} ({n} messages), {pub} published"
print(f"ok: --mcap read by @mcap/core: every topic; sim/truth runs {runs} (first tick, last, messages), published {published}; {counts}")
PY
  ;;
foxglove)
  start_loop 1 10
  sleep 3   # the monitor joins a loop that is already running
  start_monitor
  node "$node_dir/foxglove.mjs" "ws://127.0.0.1:$fox" "http://127.0.0.1:$http" || fail "the Foxglove client test failed"
  wait "$sim" || fail "exo_sim exit $?"
  stop_monitor
  ;;
bad_input)
  # bad command lines: exit 2 or 3 with a message that names what is wrong
  rc=0; "$build/bin/exo_monitor" --port 70000 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q -- "--port" "$tmp/cli.err" || fail "--port 70000: exit $rc, $(cat "$tmp/cli.err")"
  rc=0; "$build/bin/exo_monitor" --bind not-an-address --port 0 --foxglove-port 0 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 3 ] && grep -q "not-an-address: not an IP address" "$tmp/cli.err" || fail "--bind: exit $rc, $(cat "$tmp/cli.err")"
  rc=0; "$build/bin/exo_monitor" --www /nonexistent --port 0 --foxglove-port 0 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 3 ] && grep -q "/nonexistent: no index.html" "$tmp/cli.err" || fail "--www: exit $rc, $(cat "$tmp/cli.err")"
  rc=0; "$build/bin/exo_monitor" --scenario /nonexistent.yaml 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "/nonexistent.yaml" "$tmp/cli.err" || fail "--scenario: exit $rc, $(cat "$tmp/cli.err")"
  echo short > "$tmp/token"
  rc=0; "$build/bin/exo_monitor" --token-file "$tmp/token" 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "$tmp/token: its first line" "$tmp/cli.err" || fail "--token-file: exit $rc, $(cat "$tmp/cli.err")"
  rc=0; "$build/bin/exo_monitor" --allow-origin evil.example 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 2 ] && grep -q "'evil.example' is not an origin" "$tmp/cli.err" || fail "--allow-origin: exit $rc, $(cat "$tmp/cli.err")"
  echo "ok: bad command lines exit 2 or 3 and say why"
  # the token from --token-file is the one printed and the one pushes need
  echo "0123456789abcdef0123456789abcdef" > "$tmp/token"
  start_monitor --client-queue-mb 2 --token-file "$tmp/token"
  [ "$token" = 0123456789abcdef0123456789abcdef ] || fail "--token-file: the monitor printed token '$token'"
  # a second monitor on the same ports: exit 3, naming the port
  rc=0; "$build/bin/exo_monitor" --port "$http" --foxglove-port 0 2> "$tmp/cli.err" || rc=$?
  [ "$rc" -eq 3 ] && grep -q "127.0.0.1:$http" "$tmp/cli.err" || fail "port in use: exit $rc, $(cat "$tmp/cli.err")"
  echo "ok: $(head -1 "$tmp/cli.err")"
  start_loop 1 14
  node "$node_dir/bad_input.mjs" "$http" "$fox" "$token" || fail "the bad-input test failed"
  kill -0 "$mon" 2>/dev/null || fail "exo_monitor died"
  wait "$sim" || fail "exo_sim exit $?"
  stop_monitor
  grep -q "is not reading" "$tmp/mon.err" || fail "the slow client was not reported"
  echo "ok: $(grep "is not reading" "$tmp/mon.err" | head -1)"
  ;;
*) echo "usage: $0 browser|foxglove|bad_input|3d BUILD_DIR NODE_DIR MODELS_DIR ARTIFACTS_DIR" >&2; exit 2 ;;
esac
echo "ok ($mode)"
