#!/usr/bin/env bash
# DDS-Security end to end (issue 22): a keystore from scripts/keystore.sh; the lockstep loop
# (exo_sim, exo_controller, exo_record) joined with it gives the in-process run's logs byte for
# byte, and exo_push's push reaches a secure simulator in real time; keystore.sh check passes it
# and names what is wrong in broken copies (one CA for both, a certificate of another CA, a
# permissions file signed without -text, a missing key); a program given a bad keystore exits 2
# naming the file.
# Usage: secure_loop_test.sh BIN_DIR MODELS_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1 models=$2 scripts=$3
source "$(dirname "$0")/test_lib.sh"
pids=()
cleanup_pids() { for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null || true; done; }
trap 'cleanup_pids; rm -rf "$tmp"' EXIT
export EXO_DDS_DOMAIN=$((10 + $$ % 90))
ks=$tmp/keys
"$scripts/keystore.sh" -k "$ks" init > "$tmp/init.out" || fail "keystore.sh init: $(cat "$tmp/init.out")"
"$scripts/keystore.sh" -k "$ks" check > "$tmp/check.out" || fail "keystore.sh check on a new keystore: $(cat "$tmp/check.out")"
grep -q "5 identities ok" "$tmp/check.out" || fail "check: $(cat "$tmp/check.out")"
echo "ok: keystore.sh init and check: $(tail -1 "$tmp/check.out")"

# 1. the secure lockstep loop = the in-process run, byte for byte
S=$models/scenarios/forward_push_200n_exo_assist.yaml
"$bin/exo_scenario" run "$S" --out "$tmp/inproc" > /dev/null || fail "in-process run"
"$bin/exo_record" --secure "$ks" --scenario "$S" --out "$tmp/dds" > /dev/null 2> "$tmp/rec.err" & rec=$!; pids+=($rec)
"$bin/exo_controller" --secure "$ks" --hardware dds --scenario "$S" 2> "$tmp/ctl.err" & ctl=$!; pids+=($ctl)
"$bin/exo_sim" --secure "$ks" --scenario "$S" --wait-recorder 2> "$tmp/sim.err" || fail "secure exo_sim exit $?: $(tail -3 "$tmp/sim.err")"
wait "$ctl" || fail "secure exo_controller exit $?"
wait "$rec" || fail "secure exo_record exit $?"
for f in truth.csv human.csv cuffs.csv exo.csv controller.csv; do
  cmp -s "$tmp/dds/$f" "$tmp/inproc/$f" || fail "secure lockstep: $f differs from the in-process run"
done
echo "ok: the secure lockstep loop gives the in-process logs byte for byte ($(($(wc -l < "$tmp/dds/truth.csv") - 1)) ticks)"

# 2. a push from exo_push (its own identity) reaches a secure simulator in real time; the
#    environment variable instead of --secure
standing=$models/scenarios/quiet_standing_exo_zero_torque.yaml
EXO_DDS_KEYSTORE=$ks "$bin/exo_sim" --scenario "$standing" --realtime --duration-s 6 2> "$tmp/sim2.err" & sim=$!; pids+=($sim)
sleep 1
EXO_DDS_KEYSTORE=$ks "$bin/exo_push" --force-n 150 --direction-deg 0 --wait-s 5 > "$tmp/push.out" 2>&1 || fail "secure exo_push: $(cat "$tmp/push.out")"
wait "$sim" || fail "secure real-time exo_sim exit $?"
grep -q "exo_sim: push .*150 N at 0 deg" "$tmp/sim2.err" || fail "the secure simulator did not take the push: $(tail -3 "$tmp/sim2.err")"
echo "ok: exo_push's push reached the secure simulator: $(grep -m1 "exo_sim: push" "$tmp/sim2.err")"

# the benchmark's secure rows (figures not asserted: a bench command)
"$bin/exo_dds_bench" --samples 50 --domain "$EXO_DDS_DOMAIN" --secure "$ks" > "$tmp/bench.out" 2>&1 || fail "exo_dds_bench --secure: $(cat "$tmp/bench.out")"
grep -q "realtime secure ENCRYPT" "$tmp/bench.out" && grep -q "realtime, no intra" "$tmp/bench.out" || fail "exo_dds_bench --secure rows: $(cat "$tmp/bench.out")"
echo "ok: $(grep "realtime secure" "$tmp/bench.out")"

# 3. keystore.sh check names what is wrong; the programs refuse a bad keystore naming the file
bad() { # NAME: a copy of the keystore to break
  rm -rf "$tmp/$1"; cp -r "$ks" "$tmp/$1"; echo "$tmp/$1"
}
expect_check() { # DIR TEXT
  local rc=0
  "$scripts/keystore.sh" -k "$1" check > "$tmp/check.out" 2>&1 || rc=$?
  [ "$rc" -eq 1 ] && grep -q "$2" "$tmp/check.out" || fail "check $1: exit $rc, expected '$2': $(cat "$tmp/check.out")"
  echo "ok: check: $(grep -m1 FAIL "$tmp/check.out")"
}
k=$(bad one_ca); cp "$k/ca/identity_ca.cert.pem" "$k/ca/permissions_ca.cert.pem"
expect_check "$k" "permissions_ca.cert.pem: the same key as the identity CA"
"$scripts/keystore.sh" -k "$tmp/other" init > /dev/null
k=$(bad foreign); cp "$tmp/other/enclaves/sim/cert.pem" "$k/enclaves/sim/cert.pem"
expect_check "$k" "enclaves/sim/cert.pem: not issued by ca/identity_ca.cert.pem"
k=$(bad notext)
openssl smime -sign -md sha256 -in "$k/enclaves/push/permissions.xml" -out "$k/enclaves/push/permissions.p7s" \
  -signer "$k/ca/permissions_ca.cert.pem" -inkey "$k/private/permissions_ca.key.pem"
expect_check "$k" "enclaves/push/permissions.p7s: not signed by ca/permissions_ca.cert.pem with 'openssl smime -sign -text'"
k=$(bad nokey); rm "$k/enclaves/controller/key.pem"
expect_check "$k" "enclaves/controller/key.pem: missing"
rc=0; "$bin/exo_controller" --secure "$k" --hardware dds --scenario "$S" 2> "$tmp/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "DDS-Security: $k/enclaves/controller/key.pem: missing" "$tmp/bad.err" \
  || fail "exo_controller with a missing key: exit $rc, $(cat "$tmp/bad.err")"
echo "ok: $(head -1 "$tmp/bad.err")"
rc=0; "$bin/exo_sim" --secure "$tmp/one_ca" --scenario "$S" 2> "$tmp/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "permissions_ca.cert.pem: the same key as the identity CA" "$tmp/bad.err" \
  || fail "exo_sim with one CA: exit $rc, $(cat "$tmp/bad.err")"
rc=0; EXO_DDS_KEYSTORE=$tmp/nowhere "$bin/exo_monitor" --port 0 --foxglove-port 0 2> "$tmp/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q "$tmp/nowhere: not a folder" "$tmp/bad.err" \
  || fail "exo_monitor with no keystore folder: exit $rc, $(cat "$tmp/bad.err")"
echo "ok: a bad keystore stops the programs with exit 2, naming the file"
echo "secure_loop_test: ok"
