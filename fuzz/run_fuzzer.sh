#!/usr/bin/env bash
# One fuzzer for a fixed time from its seed corpus (a copy: the repository's stays as it is) and the
# seeds fuzz/seeds/NAME makes from the repository's files, then
# on its regression inputs. A crash leaves its input in ARTIFACTS (default: build's fuzz-artifacts)
# and fails: copy it into fuzz/regressions/NAME to keep it as a test once fixed.
# Usage: run_fuzzer.sh FUZZER_EXE FUZZ_DIR SECONDS
set -euo pipefail
exe=$1 dir=$2 seconds=$3
name=$(basename "$exe")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
artifacts=${EXO_FUZZ_ARTIFACTS:-$(dirname "$exe")/../fuzz-artifacts}/$name
mkdir -p "$artifacts" "$work/corpus"
[ -d "$dir/corpus/$name" ] && cp "$dir/corpus/$name"/* "$work/corpus/" 2> /dev/null || true
# seeds made from the repository's files as they are now (fuzz/seeds/NAME: a selector byte in hex
# and a path per line), so that a new required key never leaves a stale copy behind
if [ -f "$dir/seeds/$name" ]; then
  n=0
  while read -r selector path || [ -n "$selector" ]; do
    case "$selector" in '' | '#'*) continue ;; esac
    [[ $selector =~ ^[0-9a-f]{2}$ ]] || { echo "FAIL: $dir/seeds/$name: '$selector' is not a byte in hex" >&2; exit 1; }
    [ -f "$dir/../$path" ] || { echo "FAIL: $dir/seeds/$name names $path, which is not there" >&2; exit 1; }
    { printf "\\x$selector"; cat "$dir/../$path"; } > "$work/corpus/model_$n"
    n=$((n + 1))
  done < "$dir/seeds/$name"
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
rc=0
"$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$work/corpus" > "$work/log" 2>&1 || rc=$?
grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb|cov: " "$work/log" | tail -4
if [ "$rc" -ne 0 ]; then
  tail -40 "$work/log"
  echo "FAIL: $name found a crash (exit $rc); its input is in $artifacts" >&2
  exit 1
fi
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log")
echo "$name: $runs runs in $seconds s, no crash; corpus $(ls "$work/corpus" | wc -l) inputs"
if [ -d "$dir/regressions/$name" ] && [ -n "$(ls -A "$dir/regressions/$name")" ]; then
  "$exe" "$dir/regressions/$name"/* > "$work/regress.log" 2>&1 || { tail -30 "$work/regress.log"; echo "FAIL: $name: a regression input crashes again" >&2; exit 1; }
  echo "$name: $(ls "$dir/regressions/$name" | wc -l) regression inputs pass"
fi
