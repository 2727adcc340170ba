#!/usr/bin/env bash
# exo_drive_check, the first-time bench checks (docs/bench_hil.md), against exo_drive_emu's strict
# drives over the user-space bus, in real time:
#   1. sign: a drive whose position follows its torque passes; one whose encoder polarity is set
#      against its torque (0x607E) is refused, naming it;
#   2. units: an EPOS4 reporting rpm, read as rpm, agrees; read as counts/s (a wrong map), the
#      check says "set velocity_unit: rpm"; a count by hand that differs names the encoder;
#   3. kill: the drive drops its torque within drive_watchdog_ms after the master stops;
#   4. bad input.
# Usage: drive_check_test.sh BIN_DIR MODELS_DIR
set -euo pipefail
bin=$1
models=$2
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  [ -n "${KEEP_TMP:-}" ] && echo "kept $tmp" >&2 || rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
port=$((47300 + ($$ % 300) * 2))
rt=()
if chrt -f 1 true 2>/dev/null; then rt=(--rt-priority 30); fi
sed -e "s/udp:47100/udp:$port/" "$models/hil/bench_right_knee.yaml" > "$tmp/generic.yaml"
sed -e 's/    profile: generic402 /    profile: epos4 /' -e 's/    velocity_pdo: false /    velocity_pdo: true /' \
  "$tmp/generic.yaml" > "$tmp/epos4.yaml"
grep -q "profile: epos4 " "$tmp/epos4.yaml" && grep -q "velocity_pdo: true " "$tmp/epos4.yaml" \
  || fail "the bench map's profile or velocity_pdo line changed"
sed -e 's/    velocity_pdo: true /    velocity_unit: counts_per_s\n    velocity_pdo: true /' "$tmp/epos4.yaml" > "$tmp/epos4_wrong.yaml"

# check NAME WANT_RC WANT_TEXT MAP EMU_ARGS -- CHECK_ARGS: one emulated drive, one check
check() {
  local name=$1 want=$2 text=$3 map=$4; shift 4
  local emu=() args=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do emu+=("$1"); shift; done
  shift
  args=("$@")
  "$bin/exo_drive_emu" --joints "$map" --load-inertia 0.5 --duration-s 8 "${rt[@]}" "${emu[@]}" \
    2> "$tmp/$name.emu" & local e=$!; pids+=($e)
  sleep 0.3
  local rc=0
  "$bin/exo_drive_check" "${args[@]}" --joints "$map" > "$tmp/$name.out" 2> "$tmp/$name.err" || rc=$?
  kill "$e" 2>/dev/null || true; wait "$e" 2>/dev/null || true
  [ "$rc" -eq "$want" ] || fail "$name: exit $rc, expected $want: $(cat "$tmp/$name.out") $(tail -3 "$tmp/$name.err")"
  grep -qF -- "$text" "$tmp/$name.out" || fail "$name: expected '$text' in: $(cat "$tmp/$name.out")"
  echo "  $name: $(tail -1 "$tmp/$name.out")"
}

check sign_ok 0 "the drive's position follows its torque" "$tmp/generic.yaml" -- sign
check sign_polarity 1 "its position polarity (0x607E bit 7" "$tmp/generic.yaml" --encoder-inverted -- sign
echo "ok 1: sign"
check units_rpm 0 "position and velocity agree" "$tmp/epos4.yaml" -- units --seconds 1 --percent 3 --revolutions 0
check units_wrong 1 "the drive reports rpm: set velocity_unit: rpm" "$tmp/epos4_wrong.yaml" -- units --seconds 1 --percent 3 --revolutions 0
check units_by_hand 1 "encoder_counts_per_rev (or gear_ratio) is off" "$tmp/epos4.yaml" -- units --seconds 1 --percent 3 --revolutions 1
echo "ok 2: units"
check kill 0 "within drive_watchdog_ms (30)" "$tmp/generic.yaml" -- kill
grep -q "EMCY 0x8130" "$tmp/kill.out" || fail "kill: no EMCY 0x8130: $(cat "$tmp/kill.out")"
echo "ok 3: kill: $(grep "left operation enabled" "$tmp/kill.out")"

expect2() {
  local want=$1; shift
  local rc=0; "$@" > "$tmp/out" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "expected exit 2 from $*, got $rc: $(cat "$tmp/out")"
  grep -qF -- "$want" "$tmp/out" || fail "expected '$want' from $*: $(cat "$tmp/out")"
}
expect2 "expected a check first: sign, units or kill" "$bin/exo_drive_check"
expect2 "check 'spin': expected sign, units or kill" "$bin/exo_drive_check" spin --joints "$tmp/generic.yaml"
expect2 "--joints FILE is required" "$bin/exo_drive_check" sign
expect2 "--joint left_knee_flex_ext: not a joint of" "$bin/exo_drive_check" sign --joints "$tmp/generic.yaml" --joint left_knee_flex_ext
expect2 "--percent '50': expected a number in [0, 20]" "$bin/exo_drive_check" kill --joints "$tmp/generic.yaml" --percent 50
rc=0; timeout 60 "$bin/exo_drive_check" sign --joints "$tmp/generic.yaml" > "$tmp/out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && grep -q "did not come up: boot-up timeout" "$tmp/out" || fail "no drive: exit $rc: $(tail -2 "$tmp/out")"
echo "ok 4: bad input: exit 2 naming it; no drive on the bus: exit 3, boot-up timeout"
