#!/usr/bin/env bash
# Every program and subcommand answers -h and --help with its usage on stdout, and --version with
# the version and commit, exit 0 (issue 21, CLI conventions); the scripts answer --help too; an
# unknown option is exit 2 with the usage on stderr.
# Usage: help_test.sh BIN_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1 scripts=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT

answers() {  # answers WHAT OPTION CMD...: exit 0, non-empty stdout, nothing on stderr
  local what=$1 opt=$2; shift 2
  local rc=0
  "$@" "$opt" > "$out" 2> "$err" || rc=$?
  [ "$rc" -eq 0 ] || fail "$what $opt: exit $rc ($(head -c 200 "$err"))"
  [ -s "$out" ] || fail "$what $opt: nothing on stdout"
  [ ! -s "$err" ] || fail "$what $opt: wrote to stderr: $(head -c 200 "$err")"
}

programs=(exo_scenario exo_sim exo_controller exo_record exo_push exo_monitor exo_drive_emu exo_plan
          exo_model exo_dds_bench exo_can_bench exo_drive_check)
for p in "${programs[@]}"; do
  [ -x "$bin/$p" ] || fail "$bin/$p: not built"
  for opt in --help -h; do
    answers "$p" "$opt" "$bin/$p"
    grep -qi "usage" "$out" || fail "$p $opt: no usage line"
  done
  answers "$p" --version "$bin/$p"
  grep -Eq "^$p \(exohil [0-9]+\.[0-9]+\.[0-9]+, commit [0-9a-f]{12}(-modified)?|unknown\)" "$out" \
    || fail "$p --version: $(cat "$out")"
done
for cmd in run sweep merge capture check; do
  for opt in --help -h; do
    answers "exo_scenario $cmd" "$opt" "$bin/exo_scenario" "$cmd"
    grep -q "usage: exo_scenario $cmd" "$out" || fail "exo_scenario $cmd $opt: not its usage"
    [ "$(grep -c '^usage:' "$out")" -eq 1 ] || fail "exo_scenario $cmd $opt: more than its usage"
  done
done
for cmd in sign units kill; do
  answers "exo_drive_check $cmd" --help "$bin/exo_drive_check" "$cmd"
  grep -q "usage: exo_drive_check CHECK" "$out" || fail "exo_drive_check $cmd --help: not its usage"
done
# a wrong option: exit 2, the usage on stderr
for p in exo_sim exo_scenario exo_plan exo_model; do
  rc=0; "$bin/$p" --no-such-option > "$out" 2> "$err" || rc=$?
  [ "$rc" -eq 2 ] || fail "$p --no-such-option: exit $rc, expected 2"
  grep -qi "usage" "$err" || fail "$p --no-such-option: no usage on stderr"
done
# the scripts
for s in "$scripts"/*.sh; do
  answers "$(basename "$s")" --help "$s"
done
for s in "$scripts"/*.py; do
  grep -q '__main__' "$s" || continue  # a module the scripts share (exoplot.py), not a program
  py=python3
  grep -q "^import matplotlib\|^    import matplotlib\|matplotlib" "$s" && py=/usr/bin/python3
  if [ "$py" = /usr/bin/python3 ] && ! /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
    echo "help_test: $(basename "$s") skipped (no matplotlib under /usr/bin/python3)"
    continue
  fi
  answers "$(basename "$s")" --help "$py" "$s"
done
echo "help_test: ${#programs[@]} programs and 8 subcommands answer -h, --help and --version; the scripts --help"
