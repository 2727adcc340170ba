#!/usr/bin/env bash
# scripts/slurm_sweep.sh against a real one-node Slurm (Debian's slurm-wlm and munge, started by
# scripts/slurm_local.sh in a temporary folder and stopped by its pids at the end, whatever
# happens; every wait has a timeout):
#   1. a sweep as a 4-shard array into one folder and its merge job: the merged table equals
#      the single-machine run byte for byte; the job ids printed; --wait's progress lines
#   2. a capturability map as a 3-shard array (--capture): the single-machine map
#   3. submitted again: every run resumed, nothing run twice, the same table
#   4. a shard that fails: the merge is cancelled, not pending for ever (--kill-on-invalid-dep),
#      and --wait exits 1 naming it
# The waits add up to less than ctest's 600 s, so the clean-up always runs.
# Skipped (77) without root: slurmd runs jobs as their users.
# Usage: slurm_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1 models=$(cd "$2" && pwd) scripts=$(cd "$3" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
# bad input first (no cluster needed): exit 2 and a message naming what is wrong
expect2() {  # expect2 "message" args...
  local msg=$1 rc=0 e
  shift
  e=$("$scripts/slurm_sweep.sh" "$@" 2>&1 > /dev/null) || rc=$?
  [ $rc -eq 2 ] && grep -qF -- "$msg" <<< "$e" || fail "slurm_sweep.sh $*: exit $rc, '$e' (expected 2, '$msg')"
}
spec=$models/sweeps/ci_small.yaml
expect2 "--out is required" "$spec" --shards 2
expect2 "--shards: 'x': expected a positive integer" "$spec" --out /nonexistent --shards x
expect2 "--shards: '': expected a positive integer" "$spec" --out /nonexistent
expect2 "no/such.yaml: no such file" no/such.yaml --out /nonexistent --shards 2
expect2 "unknown option '--nodes'" "$spec" --out /nonexistent --shards 2 --nodes 3
expect2 "--cpus needs a value" "$spec" --out /nonexistent --shards 2 --cpus
expect2 "--bin /nonexistent/exo: not an executable" "$spec" --out /nonexistent --shards 2 --bin /nonexistent/exo
echo "ok 0: bad input exits 2 naming it"
[ "$(id -u)" -eq 0 ] || { echo "SKIP: a one-node Slurm needs root"; exit 77; }
for b in slurmctld slurmd munged sbatch; do
  command -v "$b" > /dev/null || fail "$b not found: scripts/setup.sh installs slurm-wlm and munge"
done
tmp=$(mktemp -d)
chmod 755 "$tmp"
cluster=$tmp/cluster
cleanup() {
  "$scripts/slurm_local.sh" stop "$cluster" || true
  # every daemon started here is gone (checked by its pid file)
  for f in "$cluster"/run/*.pid; do
    [ -s "$f" ] && kill -0 "$(cat "$f")" 2> /dev/null && echo "FAIL: $(basename "$f" .pid) still runs" >&2
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
t0=$(date +%s.%N)
env=$(timeout 30 "$scripts/slurm_local.sh" start "$cluster") || fail "the cluster did not start"
eval "$env"
echo "the one-node cluster is up in $(echo "$(date +%s.%N) - $t0" | awk '{printf "%.1f", $1 - $3}') s"

# 1. a sweep: 4 shards, one folder, a merge job
t1=$(date +%s)
timeout 150 "$scripts/slurm_sweep.sh" "$spec" --out "$tmp/sw" --shards 4 --bin "$bin" --time 10:00 --mem 1G \
  --wait > "$tmp/sw.out" 2> "$tmp/sw.err" || fail "slurm_sweep exit $?: $(cat "$tmp/sw.out" "$tmp/sw.err")"
t2=$(date +%s)
grep -Eq "^slurm_sweep: array job [0-9]+ \(4 shards of sweep ci_small.yaml\), merge job [0-9]+ " "$tmp/sw.out" ||
  fail "job ids: $(cat "$tmp/sw.out")"
grep -q "slurm_sweep: 4 / 4 runs, 0 failed" "$tmp/sw.err" || fail "progress: $(cat "$tmp/sw.err")"
grep -q "merge job [0-9]* ended with exit 0" "$tmp/sw.err" || fail "merge: $(cat "$tmp/sw.err")"
ls "$tmp/sw/slurm/shard_0.log" "$tmp/sw/slurm/shard_3.log" "$tmp/sw/slurm/merge.log" > /dev/null || fail "logs"
"$bin" sweep "$spec" --out "$tmp/ref" -j 2 2> "$tmp/ref.err" || fail "single-machine sweep: $(cat "$tmp/ref.err")"
t3=$(date +%s)
cmp -s "$tmp/sw/results.csv" "$tmp/ref/results.csv" ||
  fail "Slurm's table differs: $(diff "$tmp/sw/results.csv" "$tmp/ref/results.csv")"
echo "ok 1: a 4-shard array + merge ($((t2 - t1)) s; single machine -j 2: $((t3 - t2)) s): the same results.csv"

# 2. a capturability map: 3 shards
cap=$tmp/cap.yaml
cat > "$cap" <<EOF
name: slurm_capture
base: $models/scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 4.0}
directions_deg: [0, 90]
impulse_ns: [0, 60]
iterations: 1
conditions: [none, assist]
EOF
timeout 150 "$scripts/slurm_sweep.sh" "$cap" --capture --out "$tmp/cap" --shards 3 --bin "$bin" \
  --wait > "$tmp/cap.out" 2> "$tmp/cap.err" || fail "capture exit $?: $(cat "$tmp/cap.out" "$tmp/cap.err")"
"$bin" capture "$cap" --out "$tmp/cref" -j 2 2> "$tmp/cref.err" || fail "single-machine capture"
cmp -s "$tmp/cap/capture.csv" "$tmp/cref/capture.csv" ||
  fail "Slurm's map differs: $(diff "$tmp/cap/capture.csv" "$tmp/cref/capture.csv")"
grep -q '"unfinished": 0' "$tmp/cap/capture.json" || fail "capture.json: $(cat "$tmp/cap/capture.json")"
echo "ok 2: a 3-shard capture map + merge: the same capture.csv"

# 3. again: all resumed
timeout 90 "$scripts/slurm_sweep.sh" "$spec" --out "$tmp/sw" --shards 4 --bin "$bin" --wait \
  > /dev/null 2> "$tmp/again.err" || fail "resubmitted: $(cat "$tmp/again.err")"
for i in 0 1 2 3; do
  grep -q "1 done before, 0 to run" "$tmp/sw/slurm/shard_$i.log" || fail "shard $i ran again: $(cat "$tmp/sw/slurm/shard_$i.log")"
done
cmp -s "$tmp/sw/results.csv" "$tmp/ref/results.csv" || fail "the table changed"
echo "ok 3: submitted again: every run resumed, the same table"

# 4. a failing shard: the merge is cancelled and --wait says so
cat > "$tmp/failing" <<EOF
#!/usr/bin/env bash
case "\$*" in *"--shard 1/"*) echo "shard 1 fails on purpose" >&2; exit 1 ;; esac
exec $bin "\$@"
EOF
chmod +x "$tmp/failing"
rc=0
timeout 90 "$scripts/slurm_sweep.sh" "$spec" --out "$tmp/f" --shards 2 --bin "$tmp/failing" --wait \
  > /dev/null 2> "$tmp/f.err" || rc=$?
[ $rc -eq 1 ] && grep -q "merge job [0-9]* CANCELLED: a shard did not end well" "$tmp/f.err" ||
  fail "a failed shard: exit $rc: $(cat "$tmp/f.err")"
# the failing shard is named with its message, the one that ended well is not
grep -q "shard 1 (exit 1)" "$tmp/f.err" && grep -q "shard 1 fails on purpose" "$tmp/f.err" &&
  ! grep -q "shard 0 (" "$tmp/f.err" || fail "a failed shard: not named: $(cat "$tmp/f.err")"
[ -z "$(squeue -h 2> /dev/null)" ] || fail "jobs left in the queue: $(squeue)"
echo "ok 4: a failed shard cancels the merge; --wait exits 1 naming it"
echo "all Slurm tests passed"
