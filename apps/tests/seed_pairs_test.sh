#!/usr/bin/env bash
# scripts/seed_pairs.py: two modes paired by seed, McNemar's exact test. On planted results (the
# counts and p values worked out by hand), on a small real sweep, and on bad input, named.
# Usage: seed_pairs_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
run=$1 models=$(realpath "$2") scripts=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
pairs() { python3 "$scripts/seed_pairs.py" "$@"; }

# planted: 12 seeds, zero torque's rows in seed order, assist's in reverse (pairing is by seed,
# not by row). "a": assist recovers on seeds 1-10, zero torque on 1-2 and 11: 8 seeds only in
# assist, 1 only in zero torque: p = 2 (C(9,0) + C(9,1)) / 2^9 = 20 / 512 = 0.0391. "b": the same,
# but seed 6's zero-torque run diverged (left out, and seed 6 unpaired: 11 seeds) and seed 1's
# assist fell: 7 against 2, p = 2 (1 + 9 + 36) / 2^9 = 0.18; its runs as a's: 22 of 23, and mode
# by mode against a: zero torque 0 / 0 (p 1), assist 0 / 1 (p 1). "c": the same outcomes in both
# modes, no discordant seed, p = 1. "d": 1 against 1, p = 2 (1 + 2) / 4 capped at 1.
plant() {  # plant FILE ASSIST_SEEDS ZT_SEEDS [NOT_OK_SEED]
  local f=$1 as=" $2 " zs=" $3 " bad=${4:-} n=0 s fell status
  echo "run,exo.mode,seed,status,fell" > "$f"
  for s in $(seq 1 12); do
    fell=1; [[ "$zs" == *" $s "* ]] && fell=0
    status=ok; [ "$s" = "$bad" ] && status=diverged
    echo "$n,zero_torque,$s,$status,$fell" >> "$f"; n=$((n + 1))
  done
  for s in $(seq 12 -1 1); do
    fell=1; [[ "$as" == *" $s "* ]] && fell=0
    echo "$n,assist,$s,ok,$fell" >> "$f"; n=$((n + 1))
  done
}
mkdir -p "$tmp/a"
plant "$tmp/a/results.csv" "1 2 3 4 5 6 7 8 9 10" "1 2 11"
plant "$tmp/b.csv" "2 3 4 5 6 7 8 9 10" "1 2 11" 6
pairs "$tmp/a" "$tmp/b.csv=b" --against a --csv "$tmp/runs.csv" | tee "$tmp/table.md"
grep -qx '| sweep | seeds | zero_torque | assist | assist only | zero_torque only | p | as a |' \
  "$tmp/table.md" || fail "the table's head"
grep -qx '| a | 12 | 3 | 10 | 8 | 1 | 0.0391 | 24 of 24 |' "$tmp/table.md" || fail "sweep a's row"
grep -qx '| b | 11 (1 not ok, 1 unpaired) | 3 | 8 | 7 | 2 | 0.18 | 22 of 23 |' "$tmp/table.md" ||
  fail "sweep b's row"
grep -qx '| b | zero_torque | 11 | 0 | 0 | 1 |' "$tmp/table.md" || fail "b against a, zero torque"
grep -qx '| b | assist | 12 | 0 | 1 | 1 |' "$tmp/table.md" || fail "b against a, assist"
[ "$(head -1 "$tmp/runs.csv")" = "sweep,exo.mode,seed,recovered" ] || fail "--csv: its header"
[ "$(wc -l < "$tmp/runs.csv")" = 48 ] || fail "--csv: $(wc -l < "$tmp/runs.csv") lines, not 48"
grep -qx 'b,assist,1,0' "$tmp/runs.csv" || fail "--csv: b's seed 1 in assist"
# no discordant seed, and 1 against 1: p = 1; the modes the other way round: the same p
plant "$tmp/c.csv" "1 2" "1 2"
pairs "$tmp/c.csv=c" | grep -qx "| c | 12 | 2 | 2 | 0 | 0 | 1 |" || fail "no discordant seeds"
plant "$tmp/d.csv" "1" "2"
pairs "$tmp/d.csv=d" | grep -qx "| d | 12 | 1 | 1 | 1 | 1 | 1 |" || fail "p capped at 1"
pairs "$tmp/a" --modes assist,zero_torque | grep -q '| a | 12 | 10 | 3 | 1 | 8 | 0.0391 |' ||
  fail "the modes swapped"

# a real sweep: two seeds of a short run in both modes
cat > "$tmp/real.yaml" <<YAML
name: pairs_small
base: $models/scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 3.0}
parameters:
  exo.mode: [zero_torque, assist]
  seed: [1, 2]
YAML
"$run" sweep "$tmp/real.yaml" --out "$tmp/real" -j 2 > /dev/null || fail "the 4-run sweep"
pairs "$tmp/real" | tee "$tmp/real.md"
grep -Eq '^\| real \| 2 \| [0-2] \| [0-2] \| [0-2] \| [0-2] \| [0-9.e-]+ \|$' "$tmp/real.md" ||
  fail "the real sweep's row"

# bad input, named
expect() {  # expect MESSAGE ARGS...: exit 2 and the message
  local want=$1; shift
  local out rc=0
  out=$(pairs "$@" 2>&1) || rc=$?
  [ "$rc" = 2 ] || fail "$* exited $rc, not 2: $out"
  grep -qF -- "$want" <<< "$out" || fail "$*: '$out' does not say '$want'"
}
expect "no results.csv" "$tmp/none"
printf 'run,seed,status,fell\n0,1,ok,0\n' > "$tmp/nomode.csv"
expect "no column 'exo.mode'" "$tmp/nomode.csv"
printf 'run,exo.mode,seed,status,fell\n0,assist,1,ok,0\n1,assist,1,ok,1\n' > "$tmp/twice.csv"
expect "seed 1 twice in exo.mode assist" "$tmp/twice.csv"
printf 'run,exo.mode,seed,status,fell\n0,assist,1,ok,maybe\n' > "$tmp/maybe.csv"
expect "fell is 'maybe'" "$tmp/maybe.csv"
expect "two different modes, A,B" "$tmp/a" --modes assist
expect "two different modes, A,B" "$tmp/a" --modes assist,assist
expect "--against c: not one of a, b" "$tmp/a" "$tmp/b.csv=b" --against c
expect "both labelled a" "$tmp/a" "$tmp/b.csv=a"
expect "no seed run in both none and assist" "$tmp/a" --modes none,assist
printf 'run,exo.mode,seed,status,fell\n0,assist,1,ok,0\n1,assist\n' > "$tmp/short.csv"
expect "line 3: 2 cells, the header has 5" "$tmp/short.csv"
printf 'run,exo.mode,seed,status,fell\n0,assist,1,ok,\xff\n' > "$tmp/bytes.csv"
expect "cannot be read" "$tmp/bytes.csv"
expect "--csv $tmp/no/such/runs.csv" "$tmp/a" --csv "$tmp/no/such/runs.csv"
echo "seed_pairs_test: ok"
