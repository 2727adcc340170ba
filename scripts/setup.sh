#!/usr/bin/env bash
# Installs every dependency exohil uses, from Debian packages, and the Node.js test clients from npm
# (monitor/tests/node, pinned by its package-lock.json). Idempotent: quiet when all is there.
set -euo pipefail

packages=(
  cmake ninja-build g++ ccache pkg-config   # build
  libeigen3-dev                              # controller maths
  libyaml-cpp-dev                            # configuration files
  nlohmann-json3-dev                         # exo_plan JSON Lines
  libbullet-dev                              # physics (the double-precision float64 build)
  liburdfdom-dev                             # URDF models
  libgtest-dev libgmock-dev                  # unit tests
  libbenchmark-dev                           # benchmarks
  libfastrtps-dev libfastcdr-dev fastddsgen  # DDS between the processes (Fast DDS 2.9, fastddsgen 2.3)
  clang-format clang-tidy                    # style and static checks (scripts/lint.sh)
  python3                                    # test helpers (standard library only)
  python3-matplotlib                         # the report plots of scripts/run.sh (run by /usr/bin/python3)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
  echo "setup: done"
fi

# the official MCAP reader for the monitor's tests (their ctest cases skip without Node.js)
node_dir="$(dirname "$0")/../monitor/tests/node"
if command -v npm > /dev/null && [ ! -d "$node_dir/node_modules/@mcap/core" ]; then
  echo "setup: npm ci in monitor/tests/node"
  (cd "$node_dir" && npm ci --no-audit --no-fund --loglevel=error > /dev/null)
fi
