#!/usr/bin/env bash
# exo_model writes the URDF the repository ships (well-formed XML), and rejects bad subjects.
set -euo pipefail
model=$1
models=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$model" human --height 1.68 --mass 67.7 > "$tmp/human.urdf"
"$model" exo --height 1.68 --mass 67.7 > "$tmp/exo.urdf"
cmp -s "$tmp/human.urdf" "$models/human.urdf" || { echo "models/human.urdf is not what exo_model writes (regenerate it)"; exit 1; }
cmp -s "$tmp/exo.urdf" "$models/exo.urdf" || { echo "models/exo.urdf is not what exo_model writes (regenerate it)"; exit 1; }
# well-formed XML for any parser, not only urdfdom's (viewers, browsers: no "--" in a comment)
python3 -c 'import sys, xml.etree.ElementTree as E; [E.parse(f) for f in sys.argv[1:]]' "$tmp/human.urdf" "$tmp/exo.urdf" ||
  { echo "the URDFs are not well-formed XML"; exit 1; }
"$model" human --height 1.90 --mass 90 > "$tmp/tall.urdf"   # to a file: grep -q on a pipe would SIGPIPE the writer
grep -q "<mass value='61.02'/>" "$tmp/tall.urdf" || { echo "HAT mass of a 90 kg subject"; exit 1; }
set +e
"$model" human --height 3.5 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "height 3.5" "$tmp/err" || { echo "bad height: exit $rc: $(cat "$tmp/err")"; exit 1; }
echo "exo_model: checks passed"
