#!/usr/bin/env bash
# Runs every test: installs dependencies, configures (warnings as errors), builds with ccache,
# runs ctest, then the sanitizer stage (scripts/sanitize.sh: ASan+UBSan, TSan, the fuzzers for a
# fixed time), then the style and static checks. Usage: scripts/test.sh
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
# the kernel (Debian's, unpacked, never installed) of the VM the SocketCAN tests run in
scripts/vcan_vm_setup.sh
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
cmake --preset ci > /dev/null
cmake --build --preset ci
ctest --preset ci -j2
scripts/sanitize.sh
scripts/lint.sh build/ci
