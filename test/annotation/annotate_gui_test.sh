#!/usr/bin/env bash
# The annotator window tested for real (issue 5): a private Xvfb display, `trailpatch annotate`
# on a recording the test writes itself, driven by xdotool with real (XTEST) key presses and
# mouse clicks: End / Home, step frames, L / R / P, click two footsteps, step the subject video,
# drag one, undo, redo, right-click delete, jump to a footstep from the list, quit. A missing Xvfb or xdotool fails the test (it is
# never skipped). After each action the file on disk is checked (every change is saved
# at once), at the end it must hold exactly one footstep at the right frame and pixel. A
# screenshot is kept as a test artefact.
# Usage: annotate_gui_test.sh TRAILPATCH ANNOTATION_FIXTURE X11_SCREENSHOT ARTIFACT_DIR
set -euo pipefail

trailpatch=$1 fixture=$2 screenshot=$3 artifacts=$4
work="$artifacts/annotate_gui"
rm -rf "$work"
mkdir -p "$work"
log="$work/annotate.log"

fail() {
  echo "FAIL: $*" >&2
  if [[ -f "$log" ]]; then
    echo "--- annotate log ---" >&2
    cat "$log" >&2
  fi
  if [[ -n "${DISPLAY:-}" ]]; then "$screenshot" "$work/failure.png" >&2 || true; fi
  exit 1
}

for tool in Xvfb xdotool; do
  command -v "$tool" >/dev/null || fail "$tool is not installed (scripts/build installs xvfb and xdotool)"
done

# Inputs: a 640x480 recording of the analytic test scene (20 frames) and a 60-frame video.
"$fixture" "$work" 640 480 20 60 || fail "cannot write the test recording"

# A display of our own (-displayfd picks a free number).
xvfb_pid=""
app_pid=""
cleanup() {
  if [[ -n "$app_pid" ]] && kill -0 "$app_pid" 2>/dev/null; then kill "$app_pid" 2>/dev/null || true; fi
  if [[ -n "$xvfb_pid" ]]; then kill "$xvfb_pid" 2>/dev/null || true; wait "$xvfb_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
exec 5>"$work/display"
Xvfb -displayfd 5 -screen 0 1600x1000x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
xvfb_pid=$!
exec 5>&-
for _ in $(seq 100); do
  [[ -s "$work/display" ]] && break
  sleep 0.1
done
[[ -s "$work/display" ]] || fail "Xvfb did not start: $(cat "$work/xvfb.log")"
export DISPLAY=":$(tr -d '[:space:]' <"$work/display")"
echo "Xvfb on $DISPLAY"

ann="$work/footsteps.json"
layout="$work/layout.json"
"$trailpatch" annotate "$work/rec" --annotations "$ann" --video "$work/video.avi" \
  --subject s1 --trail t1 --layout-out "$layout" >"$log" 2>&1 &
app_pid=$!

# The layout file (written by the window, keys sorted, one per line) gives the screen position of
# image pixel (0, 0) and the window's state after each action.
field() { sed -n "s/^  \"$1\": \([^,]*\),\{0,1\}$/\1/p" "$layout" 2>/dev/null; }
wait_for() {  # wait_for KEY VALUE: until the window reports KEY == VALUE (10 s).
  for _ in $(seq 100); do
    [[ "$(field "$1")" == "$2" ]] && return 0
    kill -0 "$app_pid" 2>/dev/null || fail "the annotator exited early"
    sleep 0.1
  done
  fail "timed out waiting for $1 = $2 (it is '$(field "$1")')"
}
for _ in $(seq 300); do
  [[ -n "$(field window_id)" ]] && break
  kill -0 "$app_pid" 2>/dev/null || fail "the annotator exited before showing its window"
  sleep 0.1
done
[[ -n "$(field window_id)" ]] || fail "the window did not appear"
[[ "$(field scale)" == "1.0" ]] || fail "expected the image at 1:1 scale, got $(field scale)"
sleep 0.5
wid=$(field window_id)
ix=$(field image_x)
iy=$(field image_y)
echo "window $wid, image pixel (0, 0) at screen ($ix, $iy)"
xdotool windowfocus --sync "$wid" || fail "cannot focus the window"

# The footsteps on disk as CSV rows (our own export; tested on its own in cli_annotation_test).
rows() {
  "$trailpatch" export-csv "$ann" --out "$work/rows.csv" >/dev/null || fail "the saved file does not load"
  tail -n +2 "$work/rows.csv"
}
click() {  # click U V [BUTTON]: at image pixel (U, V); at scale 1 screen = origin + pixel.
  xdotool mousemove --sync $((ix + $1)) $((iy + $2)) click "${3:-1}"
}

# 0. End / Home jump to the last and the first frame (20 frames: 0..19).
xdotool key End
wait_for frame 19
xdotool key Home
wait_for frame 0

# 1. Three frames forward, left foot, click: footstep 1 at frame 3, pixel (100, 120).
xdotool key Right Right Right
wait_for frame 3
xdotool key l
click 100 120
wait_for footsteps 1
[[ "$(rows)" =~ ^1,3,[0-9.]+,100,120,left,s1,t1,1,,video.avi,0$ ]] || fail "after the first click the file holds: $(rows)"

# 2. Ten frames forward (nothing is selected there, so R and P set the defaults for new
#    footsteps), the subject video five frames on (and > / < ten on and back), click: footstep 2
#    at frame 13, right foot, pass 2.
xdotool key shift+Right
wait_for frame 13
wait_for selected 0
xdotool key r p
xdotool key period period period period period
wait_for video_frame 5
xdotool key greater
wait_for video_frame 15
xdotool key less
wait_for video_frame 5
click 300 200
wait_for footsteps 2
[[ "$(rows | sed -n 2p)" =~ ^2,13,[0-9.]+,300,200,right,s1,t1,2,,video.avi,5$ ]] || fail "second footstep: $(rows)"
[[ "$(rows | sed -n 1p)" =~ ^1,3,[0-9.]+,100,120,left,s1,t1,1,,video.avi,0$ ]] || fail "R / P changed the first footstep: $(rows)"

# 3. Drag it 10 px right and 5 down.
rev=$(field revision)
xdotool mousemove --sync $((ix + 300)) $((iy + 200)) mousedown 1
xdotool mousemove --sync $((ix + 305)) $((iy + 203))
xdotool mousemove --sync $((ix + 310)) $((iy + 205)) mouseup 1
wait_for revision $((rev + 1))
[[ "$(rows | sed -n 2p)" =~ ^2,13,[0-9.]+,310,205, ]] || fail "after the drag: $(rows)"

# 4. Undo the drag, undo the second click, redo it.
xdotool key ctrl+z
wait_for revision $((rev + 2))
[[ "$(rows | sed -n 2p)" =~ ^2,13,[0-9.]+,300,200, ]] || fail "after undoing the drag: $(rows)"
xdotool key ctrl+z
wait_for footsteps 1
xdotool key ctrl+y
wait_for footsteps 2
[[ "$(rows | sed -n 2p)" =~ ^2,13,[0-9.]+,300,200, ]] || fail "after redo: $(rows)"

# 5. Right-click deletes it (the view is on frame 13, where the redo happened).
wait_for frame 13
click 300 200 3
wait_for footsteps 1

# 6. Back to the annotated frame with N, then from the first frame by clicking the footstep in
#    the list (jump-to); keep a screenshot (with the patch outline), quit.
xdotool key shift+n
wait_for frame 3
xdotool key Home
wait_for frame 0
wait_for selected 0
sleep 0.3  # The window rewrites the list's position after Qt's layout pass.
xdotool mousemove --sync "$(field list_first_x)" "$(field list_first_y)" click 1
wait_for frame 3
wait_for selected 1
sleep 0.5
"$screenshot" "$work/annotate.png" || fail "cannot take the screenshot"
[[ $(stat -c %s "$work/annotate.png") -gt 10000 ]] || fail "the screenshot $work/annotate.png is (nearly) empty"
xdotool key q
for _ in $(seq 100); do
  kill -0 "$app_pid" 2>/dev/null || break
  sleep 0.1
done
kill -0 "$app_pid" 2>/dev/null && fail "the annotator did not quit on q"
status=0
wait "$app_pid" || status=$?
app_pid=""
[[ $status -eq 0 ]] || fail "the annotator exited with status $status"

# The saved file: exactly one footstep, frame 3, pixel (100, 120), valid against the recording.
n=$(rows | wc -l)
[[ $n -eq 1 ]] || fail "expected exactly one footstep, the file holds $n: $(rows)"
[[ "$(rows)" =~ ^1,3,[0-9.]+,100,120,left,s1,t1,1,,video.avi,0$ ]] || fail "final footstep: $(rows)"
"$trailpatch" validate-annotations "$ann" >"$work/validate.log" 2>&1 || fail "validation: $(cat "$work/validate.log")"
[[ -f "$ann.bak" ]] || fail "no backup of the previous version"
[[ ! -e "$ann.lock" ]] || fail "the lock file was not removed on quit"
echo "annotator GUI test passed; screenshot: $work/annotate.png"
