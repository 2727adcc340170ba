#!/usr/bin/env bash
# A sweep or a capturability map on a Slurm cluster: an array job of N shards, all writing into
# one --out folder, and a merge job after them.
#
#   scripts/slurm_sweep.sh SPEC.yaml --out DIR --shards N [--capture] [--partition P]
#       [--time T] [--mem M] [--cpus C] [--sbatch ARG]... [--bin EXO_SCENARIO] [--wait]
#       [--wait-timeout S]
#
#   --shards N      array tasks 0..N-1, each `exo_scenario sweep SPEC --out DIR --shard I/N
#                   -j C` (or `capture` with --capture); runs already in DIR are not run again,
#                   so submitting again resumes (after preemption, a time limit, a failed run)
#   --capture       SPEC is a capturability map's (exo_scenario capture)
#   --partition P, --time T, --mem M
#                   passed to sbatch for every shard (T as sbatch takes it, e.g. 2:00:00;
#                   M per node, e.g. 2G: docs/cluster.md has the figures per run)
#   --cpus C        CPUs per shard (default 1): the shard runs C simulations at a time
#   --sbatch ARG    any other sbatch option, for the shards and the merge (e.g. --sbatch
#                   --account=lab --sbatch --qos=short --sbatch --requeue); repeatable
#   --bin PATH      exo_scenario to run (default: build/release, then build/ci, of this
#                   checkout); it must be on the filesystem the nodes share, built once
#   --wait          follow the progress (runs done / total, failures, ETA) until the merge job
#                   ends; exit with the merge's code (1 when a shard failed and the merge was
#                   cancelled)
#   --wait-timeout S  give up waiting after S seconds (exit 3; the jobs keep running)
#
# Prints the two job ids ("array job 12 (4 shards), merge job 13") and keeps them, the shards'
# logs (slurm/shard_I.log) and the merge's (slurm/merge.log, slurm/merge.rc) in DIR. The merge
# writes DIR/results.csv (or capture.csv and capture.json) of every run, exit 1 naming what is
# missing. Guide: docs/cluster.md.
case "${1:-}" in -h | --help | "") sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
die() { echo "slurm_sweep: $*" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)

spec="" out="" shards="" capture=0 wait=0 wait_timeout="" cpus=1 bin=""
sb=()     # sbatch options of the shards
extra=()  # ... of the shards and the merge
while [ $# -gt 0 ]; do
  case $1 in
    --out | --shards | --partition | --time | --mem | --cpus | --sbatch | --bin | --wait-timeout)
      [ $# -ge 2 ] || die "$1 needs a value" ;;
  esac
  case $1 in
    --out) out=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --capture) capture=1; shift ;;
    --partition) sb+=(--partition "$2"); shift 2 ;;
    --time) sb+=(--time "$2"); shift 2 ;;
    --mem) sb+=(--mem "$2"); shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --sbatch) extra+=("$2"); shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --wait-timeout) wait_timeout=$2; wait=1; shift 2 ;;
    -*) die "unknown option '$1' (--help lists them)" ;;
    *) [ -z "$spec" ] || die "one spec only ('$spec', then '$1')"; spec=$1; shift ;;
  esac
done
[ -n "$spec" ] || die "a sweep or capture spec is required (--help)"
[ -f "$spec" ] || die "$spec: no such file"
[ -n "$out" ] || die "--out is required"
[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards: '$shards': expected a positive integer"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus: '$cpus': expected a positive integer"
[ -z "$wait_timeout" ] || [[ $wait_timeout =~ ^[1-9][0-9]*$ ]] || die "--wait-timeout: '$wait_timeout': expected seconds"
if [ -z "$bin" ]; then
  for b in "$root/build/release/bin/exo_scenario" "$root/build/ci/bin/exo_scenario"; do
    [ -x "$b" ] && { bin=$b; break; }
  done
  [ -n "$bin" ] || die "no exo_scenario built in $root/build: build it once where the nodes see it (cmake --preset release && cmake --build build/release -j), or give --bin"
fi
[ -x "$bin" ] || die "--bin $bin: not an executable"
command -v sbatch > /dev/null || die "sbatch not found: run this on a cluster's login node (or a one-node cluster: scripts/slurm_local.sh)"
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
spec=$(cd "$(dirname "$spec")" && pwd)/$(basename "$spec")
mkdir -p "$out/slurm"
out=$(cd "$out" && pwd)
for p in "$out" "$bin"; do
  case $p in /tmp/* | /dev/shm/* | /var/tmp/*)
    echo "slurm_sweep: note: $p is node-local on most clusters; tasks on other nodes will not see it" >&2 ;;
  esac
done
what=sweep table=results.csv
[ $capture -eq 1 ] && what=capture table=capture.csv
name=$(sed -n 's/^name: *\([A-Za-z0-9_.-]*\).*/\1/p' "$spec" | head -1)
q() { printf '%q' "$1"; }

# the shards: $SLURM_ARRAY_TASK_ID/N is right for --array=0-(N-1) without a step
# (each task leaves its exit code in slurm/shard_I.rc: what --wait names when one fails)
rm -f "$out"/slurm/shard_*.rc
array=$(sbatch --parsable --job-name "exo_${name:-sweep}" --array=0-$((shards - 1)) \
  --cpus-per-task="$cpus" ${sb[@]+"${sb[@]}"} ${extra[@]+"${extra[@]}"} --chdir "$out" -o "$out/slurm/shard_%a.log" --wrap \
  "$(q "$bin") $what $(q "$spec") --out $(q "$out") --shard \$SLURM_ARRAY_TASK_ID/$shards -j $cpus; rc=\$?; echo \$rc > $(q "$out")/slurm/shard_\$SLURM_ARRAY_TASK_ID.rc; exit \$rc") ||
  die "sbatch of the array refused (its message above)"
array=${array%%;*}
# the merge, once every shard ended well; cancelled (not pending for ever) when one did not
rm -f "$out/slurm/merge.rc"
# (the merge reads the summaries only: 1 GB and the shards' time limit, if one was given, are
# plenty; without a --mem a cluster may give it a whole node's memory, and wait for one)
msb=(--mem 1G)
for ((i = 0; i < ${#sb[@]}; i += 2)); do
  case ${sb[i]} in --partition | --time) msb+=("${sb[i]}" "${sb[i + 1]}") ;; esac
done
merge=$(sbatch --parsable --job-name "exo_${name:-sweep}_merge" --dependency="afterok:$array" \
  --kill-on-invalid-dep=yes "${msb[@]}" ${extra[@]+"${extra[@]}"} --chdir "$out" -o "$out/slurm/merge.log" --wrap \
  "$(q "$bin") merge --out $(q "$out/$table") $(q "$out"); rc=\$?; echo \$rc > $(q "$out/slurm/merge.rc"); exit \$rc") || {
  scancel "$array" 2> /dev/null || true
  die "sbatch of the merge refused (its message above); the array $array is cancelled"
}
merge=${merge%%;*}
printf 'array %s\nmerge %s\nshards %s\nwhat %s\n' "$array" "$merge" "$shards" "$what" > "$out/slurm/jobs.txt"
echo "slurm_sweep: array job $array ($shards shards of $what $(basename "$spec")), merge job $merge -> $out/$table"
[ $wait -eq 1 ] || exit 0

# the runs the whole sweep has, from the folder's sweep.json / capture.json (written by the
# first shard to start); a capture's is at most this (a bisection censored at the top ends early)
total_runs() {
  python3 - "$out" $capture <<'PY' 2> /dev/null || echo "?"
import json, os, sys
out, capture = sys.argv[1], sys.argv[2] == "1"
if capture:
    m = json.load(open(os.path.join(out, "capture.json")))
    print(f"up to {m['bisections'] * (m['iterations'] + 1)}")
else:
    print(json.load(open(os.path.join(out, "sweep.json")))["runs"])
PY
}
# (scontrol and find fail when a job or the runs folder is not there yet: nothing to count)
count() { { find "$out/runs" -mindepth 2 -maxdepth 2 -name "$1" ! -path '*.tmp*/*' ! -path '*.failed/*' 2> /dev/null || true; } | wc -l; }
# a job's states, "gone" when Slurm no longer knows it, "" when scontrol did not answer (a busy
# controller: asked again)
job_states() {
  local o
  if o=$(scontrol -o show job "$1" 2>&1); then
    sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<< "$o"
  elif grep -qi "invalid job id" <<< "$o"; then
    echo gone
  fi
}
# the shards that ended badly: a non-zero exit code in slurm/shard_I.rc, or none at all
failed_shards() {
  local i rc
  for ((i = 0; i < shards; i++)); do
    rc=$(cat "$out/slurm/shard_$i.rc" 2> /dev/null || echo "none")
    [ "$rc" = 0 ] || echo "$i $rc"
  done
}
state_of() { job_states "$1" | sort | uniq -c | awk '{printf "%s%d %s", (NR > 1 ? ", " : ""), $1, tolower($2)}'; }
t0=$(date +%s) done0=$(count summary.json) last="" silent_since="" ended_since=""
progress() {
  now=$(date +%s) el=$((now - t0))
  done_n=$(count summary.json)
  failed_n=$({ find "$out/runs" -mindepth 1 -maxdepth 1 -name '*.failed' 2> /dev/null || true; } | wc -l)
  total=$(total_runs)
  eta=""
  n=${total#up to }
  if [[ $n =~ ^[0-9]+$ ]] && [ "$done_n" -gt "$done0" ] && [ "$done_n" -lt "$n" ]; then
    eta=", about $(((n - done_n) * el / (done_n - done0))) s left"
  fi
  if [ "$total" = "?" ]; then
    line="no shard started yet, ${el} s; shards: $(state_of "$array")"
  else
    line="$done_n / $total runs, $failed_n failed, ${el} s$eta; shards: $(state_of "$array")"
  fi
  [ "$line" != "$last" ] && { echo "slurm_sweep: $line" >&2; last=$line; }
  return 0
}
while :; do
  progress
  mstate=$(job_states "$merge")
  if [ -s "$out/slurm/merge.rc" ] && [ "$mstate" != RUNNING ] && [ "$mstate" != COMPLETING ]; then
    progress  # the runs as the merge found them
    rc=$(cat "$out/slurm/merge.rc")
    tail -n 3 "$out/slurm/merge.log" >&2 || true
    echo "slurm_sweep: merge job $merge ended with exit $rc -> $out/$table" >&2
    exit "$rc"
  fi
  # scontrol silent for 60 s: the controller is not there for us
  if [ -z "$mstate" ]; then
    silent_since=${silent_since:-$now}
    [ $((now - silent_since)) -lt 60 ] || { echo "slurm_sweep: scontrol has not answered for 60 s; the jobs $array and $merge may go on (see $out/slurm)" >&2; exit 3; }
  else
    silent_since=""
  fi
  case $mstate in
    CANCELLED | TIMEOUT | NODE_FAIL | PREEMPTED | OUT_OF_MEMORY | DEADLINE | BOOT_FAIL)
      echo "slurm_sweep: merge job $merge $mstate$([ "$mstate" = CANCELLED ] && echo ": a shard did not end well"):" >&2
      failed_shards | while read -r i rc; do
        echo "  shard $i ($([ "$rc" = none ] && echo "no exit code: killed or never started" || echo "exit $rc")), $out/slurm/shard_$i.log:" >&2
        { grep -v '^\s*$' "$out/slurm/shard_$i.log" 2> /dev/null || true; } | tr '\r' '\n' | { grep -v ' runs (.* resumed, .* failed), ' || true; } | tail -n 3 | sed 's/^/    /' >&2
      done
      echo "slurm_sweep: submit again to run what is missing (runs done are kept)" >&2
      exit 1 ;;
    COMPLETED | FAILED | gone)
      # ended, but its merge.rc not seen (yet: a shared filesystem's cache): 30 s of grace
      ended_since=${ended_since:-$now}
      if [ $((now - ended_since)) -ge 30 ]; then
        echo "slurm_sweep: merge job $merge $([ "$mstate" = gone ] && echo "is gone" || echo "ended $mstate") without $out/slurm/merge.rc (see $out/slurm/merge.log)" >&2
        exit 1
      fi ;;
  esac
  if [ -n "$wait_timeout" ] && [ "$el" -ge "$wait_timeout" ]; then
    echo "slurm_sweep: still running after $wait_timeout s; jobs $array and $merge go on" >&2
    exit 3
  fi
  sleep 2
done
