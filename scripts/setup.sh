#!/usr/bin/env bash
# Installs every dependency exohil uses, from Debian packages. Idempotent: quiet when all is there.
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
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
echo "setup: done"
