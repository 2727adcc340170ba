#!/usr/bin/env bash
# The sanitizer stage of scripts/test.sh (issue 22), each in its own build folder with ccache:
#   asan   the unit tests and the lockstep integration tests under AddressSanitizer and
#          UndefinedBehaviorSanitizer (preset asan: -O1, every exohil library, the DDS types'
#          generated code too); the real-time, browser, benchmark and VM tests are left to the
#          release build, as a sanitizer's slowdown breaks their timing, not their code, and so
#          are the three longest lockstep suites (exo_scenario_cli, _sweep, exo_human_report:
#          7 of the 9 minutes the stage took with them; the pattern also leaves out
#          exo_scenario_sweep_shared, 200 starts of the release build's timing), whose code the
#          others run, and the one-node Slurm test (the sweep code it runs is the unit tests'
#          and those suites')
#          (tests/sanitizers/asan_exclude.txt)
#   tsan   the threaded parts under ThreadSanitizer (preset tsan): the user-space CAN buses and
#          the candump logger, the monitor's server, the DDS wrappers and their loop helpers
#   fuzz   scripts/fuzz.sh (every fuzzer for EXO_FUZZ_SECONDS, default 20)
# Usage: scripts/sanitize.sh [asan] [tsan] [fuzz]   (default: all three)
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/exohil-ccache}"
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(asan tsan fuzz)
sup=$PWD/tests/sanitizers

for stage in "${stages[@]}"; do
  start=$(date +%s)
  case "$stage" in
    asan)
      cmake --preset asan > /dev/null
      cmake --build --preset asan
      # new_delete_type_mismatch: Fast DDS 2.9.1 deletes its StatisticsWriterImpl through a base
      # of another size (every participant, inside libfastrtps): not exohil's, and ASan has no
      # per-library suppression for this check
      export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:new_delete_type_mismatch=0"
      export LSAN_OPTIONS="suppressions=$sup/lsan.supp:print_suppressions=0"
      export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$sup/ubsan.supp"
      # timing-bound tests (real time, browsers, benchmarks, the VM) stay in the release run
      ctest --preset asan -j2 -E "$(cat "$sup/asan_exclude.txt")"
      unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS
      ;;
    tsan)
      cmake --preset tsan > /dev/null
      cmake --build --preset tsan --target exo_hil_tests exo_monitor_tests exo_dds_tests
      export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$sup/tsan.supp"
      ctest --preset tsan -j2 -R "$(cat "$sup/tsan_tests.txt")"
      unset TSAN_OPTIONS
      ;;
    fuzz) scripts/fuzz.sh ;;
    *) echo "sanitize.sh: unknown stage '$stage' (asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
  echo "sanitize.sh: $stage passed in $(($(date +%s) - start)) s"
done
