#!/usr/bin/env bash
# An MCAP file of exo_mcap_sample read back by the official reader (@mcap/core) in Node.js.
# Usage: mcap_reader_test.sh EXO_MCAP_SAMPLE NODE_DIR
set -euo pipefail
sample=$1
dir=$2
command -v node > /dev/null || { echo "SKIP: no node"; exit 77; }
[ -d "$dir/node_modules/@mcap/core" ] || { echo "SKIP: no @mcap/core in $dir (scripts/setup.sh installs it)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$sample" "$tmp/run.mcap" 5000 > "$tmp/counts.txt"
mapfile -t expect < "$tmp/counts.txt"
node "$dir/read_mcap.mjs" "$tmp/run.mcap" "${expect[@]}"
