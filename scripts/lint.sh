#!/usr/bin/env bash
# Style (clang-format) and static checks (clang-tidy) on the project's own sources, and the
# TypeScript compiler's strict check of the dashboard (monitor/web).
# Usage: scripts/lint.sh [BUILD_DIR]   (BUILD_DIR holds compile_commands.json; default build/ci)
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/ci}

mapfile -t sources < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find controller tests -name '*.[ch]pp')
clang-format --dry-run --Werror "${sources[@]}"
echo "lint: clang-format clean on ${#sources[@]} files"

if [ ! -f "$build/compile_commands.json" ]; then
  echo "lint: $build/compile_commands.json missing; configure first (cmake --preset ci)" >&2
  exit 2
fi
# the fuzzers are built by the preset fuzz (clang) only: checked with its compile commands when
# it has been configured (scripts/fuzz.sh), else said to be skipped
mapfile -t units < <(printf '%s\n' "${sources[@]}" | grep '\.cpp$' | grep -v '^fuzz/')
mapfile -t fuzzers < <(printf '%s\n' "${sources[@]}" | grep '^fuzz/.*\.cpp$')
printf '%s\n' "${units[@]}" | xargs -P 2 -n 4 clang-tidy -p "$build" --quiet > "$build/clang-tidy.log" 2>&1 \
  || { cat "$build/clang-tidy.log" >&2; echo "lint: clang-tidy found problems" >&2; exit 1; }
echo "lint: clang-tidy clean on ${#units[@]} translation units"
if [ ${#fuzzers[@]} -gt 0 ] && [ -f build/fuzz/compile_commands.json ]; then
  printf '%s\n' "${fuzzers[@]}" | xargs -P 2 -n 4 clang-tidy -p build/fuzz --quiet > build/fuzz/clang-tidy.log 2>&1 \
    || { cat build/fuzz/clang-tidy.log >&2; echo "lint: clang-tidy found problems in fuzz/" >&2; exit 1; }
  echo "lint: clang-tidy clean on ${#fuzzers[@]} fuzzers (build/fuzz)"
elif [ ${#fuzzers[@]} -gt 0 ]; then
  echo "lint: the ${#fuzzers[@]} fuzzers not clang-tidied: no build/fuzz (scripts/fuzz.sh configures it)"
fi

tsc=monitor/web/node_modules/.bin/tsc
if [ ! -x "$tsc" ]; then
  echo "lint: $tsc missing; run scripts/setup.sh (npm ci in monitor/web)" >&2
  exit 2
fi
"$tsc" -p monitor/web
echo "lint: tsc --strict clean on $(ls monitor/web/src/*.ts | wc -l) TypeScript files"
