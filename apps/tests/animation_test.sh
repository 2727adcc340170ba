#!/usr/bin/env bash
# The runs' animations (scripts/animate_run.py): two runs of exo_scenario, a push with and without
# assistance; each animation.mp4 decodes (ffmpeg, every frame), is H.264 at 1280x540 and lasts the
# run (ffprobe, within one frame); the picture moves between a moment before the push and one
# during the step; compare.mp4 holds both side by side for as long as the longer; bad input is
# named.
# Skipped (77) without matplotlib for /usr/bin/python3 or ffmpeg (scripts/setup.sh installs both).
# Usage: animation_test.sh EXO_SCENARIO MODELS_DIR SCRIPTS_DIR
set -euo pipefail
bin=$1 models=$2 scripts=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
/usr/bin/python3 -c "import matplotlib" 2> /dev/null || { echo "SKIP: no matplotlib for /usr/bin/python3"; exit 77; }
command -v ffmpeg > /dev/null && command -v ffprobe > /dev/null || { echo "SKIP: no ffmpeg"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# the 400 N push at 3 s of the impaired user, 5 s of it: the step, and the fall with assistance
for mode in assist zero_torque; do
  sed -e 's/^duration_s: .*/duration_s: 5.0/' "$models/scenarios/forward_push_400n_impaired_exo_${mode}_falls.yaml" \
    > "$tmp/$mode.yaml"
  "$bin" run "$tmp/$mode.yaml" --out "$tmp/report/$mode" > /dev/null || true  # criteria: not the point here
  [ -s "$tmp/report/$mode/poses.csv" ] || fail "$mode: no poses.csv"
done
# poses.csv: 100 Hz, every link of both bodies (13 + 13, 7 columns each)
rows=$(($(wc -l < "$tmp/report/assist/poses.csv") - 1))
ticks=$(($(wc -l < "$tmp/report/assist/truth.csv") - 1))
cols=$(head -1 "$tmp/report/assist/poses.csv" | tr ',' '\n' | wc -l)
[ "$rows" -eq $((ticks / 10)) ] && [ "$rows" -gt 300 ] || fail "poses.csv: $rows rows for $ticks ticks"
[ "$cols" -eq $((1 + 26 * 7)) ] || fail "poses.csv: $cols columns"

/usr/bin/python3 "$scripts/animate_run.py" "$tmp/report/assist" "$tmp/report/zero_torque" 2> "$tmp/anim.err" ||
  fail "animate_run.py exit $?: $(cat "$tmp/anim.err")"
cat "$tmp/anim.err"
probe() {  # probe FILE ENTRY: a value of the video stream
  ffprobe -v error -select_streams v:0 -show_entries "stream=$2" -of default=nw=1:nk=1 "$1"
}
for mode in assist zero_torque; do
  f=$tmp/report/$mode/animation.mp4
  [ -s "$f" ] || fail "$mode: no animation.mp4"
  [ "$(probe "$f" codec_name)" = h264 ] || fail "$mode: not H.264"
  [ "$(probe "$f" width)x$(probe "$f" height)" = 1280x540 ] || fail "$mode: $(probe "$f" width)x$(probe "$f" height)"
  # every frame decodes
  err=$(ffmpeg -v error -i "$f" -f null - 2>&1) && [ -z "$err" ] || fail "$mode: does not decode: $err"
  frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of default=nw=1:nk=1 "$f")
  dur=$(ffprobe -v error -show_entries format=duration -of default=nw=1:nk=1 "$f")
  last=$(tail -1 "$tmp/report/$mode/poses.csv" | cut -d, -f1)
  # as long as the run, within a frame (25 per second)
  python3 -c "import sys; d, t, n = map(float, sys.argv[1:]); sys.exit(0 if abs(d - t) <= 0.041 and n == int(t * 25) + 1 else 1)" \
    "$dur" "$last" "$frames" || fail "$mode: $dur s and $frames frames for a run of $last s"
  # the picture moves: before the push (1 s) and in the step (3.6 s) differ
  ffmpeg -y -v error -ss 1.0 -i "$f" -frames:v 1 -f rawvideo -pix_fmt gray "$tmp/a.gray"
  ffmpeg -y -v error -ss 3.6 -i "$f" -frames:v 1 -f rawvideo -pix_fmt gray "$tmp/b.gray"
  python3 - "$tmp/a.gray" "$tmp/b.gray" <<'PY' || fail "$mode: the person does not move on screen"
import sys
a, b = open(sys.argv[1], "rb").read(), open(sys.argv[2], "rb").read()
assert len(a) == len(b) == 1280 * 540, (len(a), len(b))
dark = sum(1 for v in a if v < 128)  # something is drawn: the bodies, the axes
changed = sum(1 for x, y in zip(a, b) if abs(x - y) > 40)
print("  frame at 1.0 s: %d dark pixels; %d pixels changed by 3.6 s" % (dark, changed))
assert dark > 2000 and changed > 1000
PY
done
c=$tmp/report/compare.mp4
[ -s "$c" ] || fail "no compare.mp4"
[ "$(probe "$c" width)x$(probe "$c" height)" = 2560x540 ] || fail "compare.mp4: $(probe "$c" width)x$(probe "$c" height)"
err=$(ffmpeg -v error -i "$c" -f null - 2>&1) && [ -z "$err" ] || fail "compare.mp4 does not decode: $err"
# both pushes at 3 s: side by side from the start, as long as the longer run
longest=$(for m in assist zero_torque; do ffprobe -v error -show_entries format=duration -of default=nw=1:nk=1 "$tmp/report/$m/animation.mp4"; done | sort -g | tail -1)
python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) <= 0.1 else 1)" \
  "$(ffprobe -v error -show_entries format=duration -of default=nw=1:nk=1 "$c")" "$longest" ||
  fail "compare.mp4 does not last as long as the longer run ($longest s)"
echo "ok: two animations and compare.mp4 ($(ffprobe -v error -show_entries format=duration -of default=nw=1:nk=1 "$c") s)"

# bad input: exit 2 naming it; a run folder without poses: exit 1 naming the file
rc=0; /usr/bin/python3 "$scripts/animate_run.py" "$tmp/nowhere" 2> "$tmp/e1" || rc=$?
[ $rc -eq 2 ] && grep -q "nowhere: not a run folder" "$tmp/e1" || fail "no run folder: exit $rc $(cat "$tmp/e1")"
rc=0; /usr/bin/python3 "$scripts/animate_run.py" --fps 0 "$tmp/report/assist" 2> "$tmp/e2" || rc=$?
[ $rc -eq 2 ] && grep -q "\-\-fps needs" "$tmp/e2" || fail "--fps 0: exit $rc"
mkdir -p "$tmp/old" && cp "$tmp/report/assist/summary.json" "$tmp/old/"
rc=0; /usr/bin/python3 "$scripts/animate_run.py" "$tmp/old" 2> "$tmp/e3" || rc=$?
[ $rc -eq 1 ] && grep -q "old: no poses.csv" "$tmp/e3" || fail "no poses.csv: exit $rc $(cat "$tmp/e3")"
echo "ok: bad input named"
