#!/usr/bin/env bash
# cmake/check_layers.cmake (run at every build as the target exo_layers): the source tree passes,
# and a tree with planted violations fails with each named. Usage: layers_test.sh SOURCE_DIR CMAKE
set -euo pipefail
root=$1 cmake=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cmake" -DROOT="$root" -P "$root/cmake/check_layers.cmake" || fail "the source tree has a layer violation"

# a tree with one allowed include and three planted violations
mkdir -p "$tmp/t/sim/src" "$tmp/t/controller/src" "$tmp/t/monitor/include/exo/monitor" "$tmp/t/apps" \
         "$tmp/t/dds/src"
echo '#include "exo/common/yaml.hpp"' > "$tmp/t/sim/src/fine.cpp"
echo '#include "exo/controller/controller.hpp"' > "$tmp/t/dds/src/fine.cpp"
echo '#include "exo/controller/controller.hpp"' > "$tmp/t/sim/src/up.cpp"
echo '#include <fastdds/dds/domain/DomainParticipant.hpp>' > "$tmp/t/controller/src/dds.cpp"
touch "$tmp/t/apps/scenario.hpp"
echo '#include "scenario.hpp"' > "$tmp/t/monitor/include/exo/monitor/app.hpp"
if out=$("$cmake" -DROOT="$tmp/t" -P "$root/cmake/check_layers.cmake" 2>&1); then
  fail "planted violations passed: $out"
fi
for want in "sim/src/up.cpp: includes exo/controller/controller.hpp" \
            "controller/src/dds.cpp: includes fastdds/dds/domain/DomainParticipant.hpp" \
            "monitor/include/exo/monitor/app.hpp: includes scenario.hpp: a program's header"; do
  grep -qF "$want" <<< "$out" || fail "not named: $want in: $out"
done
grep -q "fine.cpp" <<< "$out" && fail "an allowed include was flagged: $out"
echo "layers_test: the tree passes; 3 planted violations named, 2 allowed includes not"
