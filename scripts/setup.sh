#!/usr/bin/env bash
# Installs every dependency exohil uses, from Debian packages, and the Node.js test clients from npm
# (monitor/tests/node, pinned by its package-lock.json). Idempotent: quiet when all is there.
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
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
  libmujoco-dev                              # exo_sim_bench's reference: MuJoCo stepping the same human (benchmark only)
  linux-perf                                 # the profiles of docs/benchmarks.md (perf record)
  libfastrtps-dev libfastcdr-dev fastddsgen  # DDS between the processes (Fast DDS 2.9, fastddsgen 2.3)
  clang-format clang-tidy                    # style and static checks (scripts/lint.sh)
  clang-14 libfuzzer-14-dev                  # the fuzzers (scripts/fuzz.sh)
  openssl libssl-dev                         # DDS-Security keystores (scripts/keystore.sh) and their preflight
  python3                                    # test helpers (standard library only)
  python3-matplotlib                         # the report plots of scripts/run.sh (run by /usr/bin/python3)
  libboost-dev                               # exo_monitor's HTTP and WebSocket servers (Boost.Beast)
  chromium                                   # the dashboard's browser test (driven by playwright-core)
  slurmctld slurmd slurm-client munge        # a one-node Slurm for the cluster test (scripts/slurm_local.sh)
  ffmpeg                                     # the runs' animations of scripts/run.sh (scripts/animate_run.py), ffprobe for their test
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

# npm packages, pinned by each folder's package-lock.json: the dashboard's uPlot, three.js, the
# MCAP reader and CDR decoder of its replay (@mcap/core, @foxglove/omgidl-*), the Foxglove JSON
# Schemas the build copies (@foxglove/schemas) and its bundler esbuild (monitor/web), and the
# monitor's test clients (monitor/tests/node: @mcap/core, @foxglove/ws-protocol, @foxglove/schemas,
# playwright-core for Debian's chromium)
root="$(cd "$(dirname "$0")/.." && pwd)"
if ! command -v npm > /dev/null; then
  echo "setup: npm not found: install Node.js (20 or later) with npm; the dashboard is bundled" \
       "by esbuild from npm" >&2
  exit 1
fi
for dir in monitor/web monitor/tests/node; do
  if [ ! -f "$root/$dir/node_modules/.package-lock.json" ] ||
     [ "$root/$dir/package-lock.json" -nt "$root/$dir/node_modules/.package-lock.json" ]; then
    echo "setup: npm ci in $dir"
    (cd "$root/$dir" && npm ci --no-audit --no-fund --loglevel=error > /dev/null)
  fi
done
