#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (preset fuzz: clang-14 with address, undefined and
# fuzzer-no-link on every exohil library) and runs each for SECONDS (default: EXO_FUZZ_SECONDS,
# else 20) from its seed corpus (fuzz/corpus/NAME and the seeds fuzz/seeds/NAME makes from the
# repository's files), then on its regression inputs (ctest names fuzz_*). A crash
# fails with its input saved in build/fuzz/fuzz-artifacts/NAME (docs/security.md, "Fuzzing").
# Usage: scripts/fuzz.sh [SECONDS] [CTEST_ARGS...]
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-${EXO_FUZZ_SECONDS:-20}}
shift || true
[[ $seconds =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS '$seconds': expected a whole number" >&2; exit 2; }
command -v clang++-14 > /dev/null || { echo "fuzz.sh: no clang++-14 (scripts/setup.sh installs it)" >&2; exit 2; }
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
cmake --preset fuzz -DEXO_FUZZ_SECONDS="$seconds" > /dev/null
cmake --build --preset fuzz
log=build/fuzz/fuzz.log
rc=0
ctest --preset fuzz -V "$@" > "$log" 2>&1 || rc=$?
grep -E "^[0-9]+: fuzz_[a-z_]+: |FAIL|tests passed|tests failed" "$log" || true
[ "$rc" -eq 0 ] || { echo "fuzz.sh: a fuzzer failed (the whole log: $log)" >&2; exit 1; }
