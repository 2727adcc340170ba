#!/usr/bin/env bash
# Shards sharing one --out (as a Slurm array's do): many processes started at once into one
# folder, over and over, and none may fail or run a run twice.
#   1. a fresh sweep: shards 0/2 and 1/2, each started three times at once (a requeued task, a
#      shard submitted twice): every run ran once, every process exits 0, and the table equals
#      the single-machine one (byte for byte)
#   2. 25 rounds of 8 processes resuming the finished sweep at once (the race that failed 5-15 %
#      of starts with 'cannot rename ... sweep.json.tmp'): 200 starts, 0 failures, the table
#      unchanged, no temporary file left
#   3. a claim left by a killed shard (its lock file and its half-written run) is taken again
#   4. a capture map's shards, each twice at once into one folder, merged: the single-machine map
# Usage: sweep_shared_test.sh EXO_SCENARIO MODELS_DIR
set -euo pipefail
bin=$1 models=$(cd "$2" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
spec=$models/sweeps/ci_small.yaml

# the single-machine reference
"$bin" sweep "$spec" --out "$tmp/ref" -j 2 2> "$tmp/ref.err" || fail "reference sweep: $(cat "$tmp/ref.err")"

# 1. six processes, two shards, one folder
pids=()
for k in 0 1 2; do
  for s in 0 1; do
    "$bin" sweep "$spec" --out "$tmp/shared" --shard $s/2 -j 1 2> "$tmp/p$k$s.err" &
    pids+=($!)
  done
done
for p in "${pids[@]}"; do wait "$p" || fail "a shard exited $?: $(cat "$tmp"/p*.err)"; done
ran=$(cat "$tmp"/p*.err | sed -n 's/.* (\([0-9]*\) ran here,.*/\1/p' | awk '{n += $1} END {print n + 0}')
[ "$ran" -eq 4 ] || fail "runs ran $ran times in all (4 runs): $(cat "$tmp"/p*.err)"
cmp -s "$tmp/shared/results.csv" "$tmp/ref/results.csv" ||
  fail "the shared folder's table differs: $(diff "$tmp/shared/results.csv" "$tmp/ref/results.csv")"
echo "ok 1: 6 processes of 2 shards in one folder: each run ran once, the single-machine table"

# 2. resumed by 8 at a time, 25 times
failures=0
for round in $(seq 25); do
  pids=()
  for k in 0 1; do
    for s in 0 1 2 3; do
      "$bin" sweep "$spec" --out "$tmp/shared" --shard $s/4 -j 1 2> "$tmp/r$k$s.err" &
      pids+=($!)
    done
  done
  for p in "${pids[@]}"; do
    wait "$p" || { failures=$((failures + 1)); cat "$tmp"/r*.err >&2; }
  done
done
[ $failures -eq 0 ] || fail "$failures of 200 resumed starts failed"
cmp -s "$tmp/shared/results.csv" "$tmp/ref/results.csv" || fail "the table changed on resume"
left=$(find "$tmp/shared" -name '*.tmp*' -o -name '*.lock' -path '*/runs/*' | head -3)
[ -z "$left" ] || fail "temporary files left: $left"
echo "ok 2: 200 starts resuming at once (25 rounds of 8): 0 failed, the table unchanged"

# 3. a killed shard's leftovers: its claim (lock file, nobody holding it) and half a run
rm -rf "$tmp/shared/runs/000002"
mkdir -p "$tmp/shared/runs/000002.tmp"
: > "$tmp/shared/runs/000002.lock"
"$bin" sweep "$spec" --out "$tmp/shared" --shard 0/2 -j 1 2> "$tmp/k.err" || fail "after a kill: $(cat "$tmp/k.err")"
grep -q "1 done before, 1 to run" "$tmp/k.err" || fail "after a kill: $(cat "$tmp/k.err")"
cmp -s "$tmp/shared/results.csv" "$tmp/ref/results.csv" || fail "the run again differs"
[ ! -e "$tmp/shared/runs/000002.lock" ] && [ ! -e "$tmp/shared/runs/000002.tmp" ] || fail "leftovers kept"
echo "ok 3: a killed shard's claim and half-written run are taken and run again"

# 4. a capture map: 4 bisections of 2 runs, 2 shards each started twice into one folder
cap=$tmp/cap.yaml
cat > "$cap" <<EOF
name: shared_capture
base: $models/scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 4.0}
directions_deg: [0, 90]
impulse_ns: [0, 60]
iterations: 1
conditions: [none, assist]
EOF
"$bin" capture "$cap" --out "$tmp/cref" -j 2 2> "$tmp/cref.err" || fail "capture: $(tail -3 "$tmp/cref.err")"
pids=()
for k in 0 1; do
  for s in 0 1; do
    "$bin" capture "$cap" --out "$tmp/cshared" --shard $s/2 -j 1 2> "$tmp/c$k$s.err" &
    pids+=($!)
  done
done
for p in "${pids[@]}"; do wait "$p" || fail "a capture shard exited $?: $(cat "$tmp"/c*.err)"; done
cmp -s "$tmp/cshared/capture.csv" "$tmp/cref/capture.csv" ||
  fail "the shared capture map differs: $(diff "$tmp/cshared/capture.csv" "$tmp/cref/capture.csv")"
"$bin" merge --out "$tmp/cmerged/capture.csv" "$tmp/cshared" 2> "$tmp/cm.err" || fail "merge: $(cat "$tmp/cm.err")"
cmp -s "$tmp/cmerged/capture.csv" "$tmp/cref/capture.csv" || fail "the merged capture map differs"
[ -s "$tmp/cmerged/capture.json" ] || fail "no capture.json beside the merged map"
# shards in folders of their own merge to the same map; one alone names what is unfinished
"$bin" capture "$cap" --out "$tmp/c0" --shard 0/2 -j 2 2> /dev/null
rc=0; "$bin" merge --out "$tmp/cm1/capture.csv" "$tmp/c0" 2> "$tmp/cm1.err" || rc=$?
[ $rc -eq 1 ] && grep -q "2 bisections unfinished: default none 90 deg, default assist 90 deg" "$tmp/cm1.err" ||
  fail "merge of one capture shard: exit $rc $(cat "$tmp/cm1.err")"
"$bin" capture "$cap" --out "$tmp/c1" --shard 1/2 -j 2 2> /dev/null
"$bin" merge --out "$tmp/cm2/capture.csv" "$tmp/c0" "$tmp/c1" 2> "$tmp/cm2.err" || fail "merge: $(cat "$tmp/cm2.err")"
cmp -s "$tmp/cm2/capture.csv" "$tmp/cref/capture.csv" || fail "capture shards merged differ"
echo "ok 4: capture shards (shared folder, each twice; and folders of their own, merged) = the single-machine map"
echo "all shared-folder tests passed"
