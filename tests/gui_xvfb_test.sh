#!/bin/bash
# The window driven as a technician would, with real X input events under Xvfb (xdotool): turn
# the r/R window on and move its lower slider, untick a sample, Ctrl+Z, Ctrl+Shift+Z, then
# kill -9; review.json must hold exactly those decisions. Reopen: they are restored; Ctrl+Q.
# Widget positions come from the window's --layout-json file, never from hard-coded pixels.
#
#   tests/gui_xvfb_test.sh SPHERECAL_EXE [WORK_DIR]
# Exit 0 pass, 1 fail, 77 skipped (no Xvfb / xdotool).
set -u
EXE=${1:?usage: gui_xvfb_test.sh SPHERECAL_EXE [WORK_DIR]}
WORK=${2:-$(mktemp -d /tmp/spherecal_gui_xvfb.XXXXXX)}
for tool in Xvfb xdotool python3; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: $tool is not installed (apt-get install xvfb xdotool)"
    exit 77
  fi
done
DISPLAY_NUM=${SPHERECAL_XVFB_DISPLAY:-99}
export DISPLAY=:$DISPLAY_NUM
export XDG_CONFIG_HOME=$WORK/config
mkdir -p "$WORK"
SESSION=$WORK/session
LAYOUT=$WORK/layout.json
REVIEW=$SESSION/review.json
XVFB_PID=""
GUI_PID=""
cleanup() {
  [ -n "$GUI_PID" ] && kill -9 "$GUI_PID" 2>/dev/null
  [ -n "$XVFB_PID" ] && kill "$XVFB_PID" 2>/dev/null
  wait 2>/dev/null
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; command -v import >/dev/null && import -window root "$WORK/fail.png" 2>/dev/null; [ -f "$REVIEW" ] && cat "$REVIEW"; exit 1; }

rm -rf "$SESSION" "$LAYOUT"
"$EXE" simulate --out "$SESSION" --seed 5 >/dev/null || fail "simulate"
Xvfb "$DISPLAY" -screen 0 1600x1000x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
XVFB_PID=$!
for _ in $(seq 50); do xdotool getmouselocation >/dev/null 2>&1 && break; sleep 0.1; done
xdotool getmouselocation >/dev/null 2>&1 || fail "Xvfb did not start (see $WORK/xvfb.log)"

# Reads a value from the layout file: widget centre ("cx"/"cy" of a widget) or a value.
layout() { python3 - "$LAYOUT" "$@" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
kind, name = sys.argv[2], sys.argv[3]
if kind == "value":
    print(j["values"].get(name, ""))
else:
    w = j["widgets"][name]
    print(int(round(w["cx"])), int(round(w["cy"])))
PY
}
# Waits until the layout file shows `name` = `want` (a value), up to 5 s.
wait_value() {
  for _ in $(seq 40); do
    [ -f "$LAYOUT" ] && [ "$(layout value "$1" 2>/dev/null)" = "$2" ] && return 0
    sleep 0.05
  done
  return 1
}
review() { python3 -c "import json,sys; j=json.load(open('$REVIEW')); print($1)"; }
click() {  # x y: hover, let frames pass (ImGui's capture flag lags a frame), press, release.
  xdotool mousemove "$1" "$2"; sleep 0.25
  xdotool mousedown 1; sleep 0.15; xdotool mouseup 1; sleep 0.3
}
start_gui() {
  rm -f "$LAYOUT"
  "$EXE" gui "$SESSION" --size 1600x1000 --layout-json "$LAYOUT" >"$WORK/gui$1.log" 2>&1 &
  GUI_PID=$!
  for _ in $(seq 200); do [ -f "$LAYOUT" ] && wait_value solving 0 && break; sleep 0.05; done
  [ -f "$LAYOUT" ] || fail "the window wrote no layout file (see $WORK/gui$1.log)"
  # No window manager: give the window the keyboard focus ourselves.
  WID=$(xdotool search --pid "$GUI_PID" 2>/dev/null | head -1)
  [ -n "$WID" ] && xdotool windowfocus "$WID" 2>/dev/null
  sleep 0.2
}

start_gui 1
[ -f "$REVIEW" ] && fail "review.json exists before any decision"
# 1. Turn the r/R window on (a decision), then click into the lower slider (another).
read -r X Y <<<"$(layout widget window.apply)"
click "$X" "$Y"
for _ in $(seq 40); do [ -f "$REVIEW" ] && break; sleep 0.05; done
[ "$(review 'j["window"]')" = "[0.6, 0.92]" ] || fail "window not turned on"
python3 - "$LAYOUT" >"$WORK/slider_target" <<'PY'
import json, sys
w = json.load(open(sys.argv[1]))["widgets"]["window.lo_slider"]
print(int(w["x"] + 0.35 * w["w"]), int(w["cy"]))
PY
read -r X Y <"$WORK/slider_target"
click "$X" "$Y"
sleep 0.3
LO=$(layout value window.lo)
[ -n "$LO" ] || fail "no slider value in the layout"
[ "$(review 'j["window"][0]')" = "$(python3 -c "print(float('$LO'))")" ] ||
  fail "review.json window[0] is not the slider's $LO"
[ "$LO" != "0.600" ] || fail "the slider did not move"
# 2. Untick sample x03.
read -r X Y <<<"$(layout widget samples.use.x03)"
click "$X" "$Y"
wait_value status.x03 rejected || fail "x03 not shown rejected after unticking"
[ "$(review '"x03" in j["rejected"]')" = "True" ] || fail "x03 not rejected in review.json"
# 3. Ctrl+Z: x03 back; 4. Ctrl+Shift+Z: rejected again.
read -r X Y <<<"$(layout widget view.3d)"
xdotool mousemove "$X" "$Y"; sleep 0.2
xdotool key ctrl+z
wait_value status.x03 used || fail "Ctrl+Z did not restore x03"
[ "$(review 'j["rejected"]')" = "[]" ] || fail "review.json after Ctrl+Z"
[ "$(review 'j["window"][0]')" = "$(python3 -c "print(float('$LO'))")" ] || fail "Ctrl+Z undid too much"
xdotool key ctrl+shift+z
wait_value status.x03 rejected || fail "Ctrl+Shift+Z did not redo"
# A screenshot of the real window for people.
command -v import >/dev/null 2>&1 && import -window root "$WORK/xvfb_window.png" 2>/dev/null
# 5. kill -9: nothing decided before it may be lost.
kill -9 "$GUI_PID"; wait "$GUI_PID" 2>/dev/null; GUI_PID=""
[ "$(review 'j["rejected"]')" = "['x03']" ] || fail "rejections after kill -9"
[ "$(review 'j["window"]')" = "[$(python3 -c "print(float('$LO'))"), 0.92]" ] || fail "window after kill -9"
cp "$REVIEW" "$WORK/review_after_kill.json"

# Reopen: restored; then measure frame times while rotating the 3D view, and quit with Ctrl+Q.
start_gui 2
wait_value status.x03 rejected || fail "rejection not restored on reopening"
[ "$(layout value window.lo)" = "$LO" ] || fail "window not restored on reopening"
read -r X Y <<<"$(layout widget view.3d)"
xdotool mousemove "$X" "$Y"; sleep 0.2
xdotool mousedown 1
for i in $(seq 30); do xdotool mousemove $((X + 6 * i)) $((Y + 2 * i)); sleep 0.05; done
xdotool mouseup 1
sleep 1
xdotool key ctrl+q
for _ in $(seq 100); do kill -0 "$GUI_PID" 2>/dev/null || break; sleep 0.05; done
kill -0 "$GUI_PID" 2>/dev/null && fail "Ctrl+Q did not close the window"
wait "$GUI_PID"; RC=$?; GUI_PID=""
[ "$RC" = 0 ] || fail "the window exited with $RC"
cmp -s "$REVIEW" "$WORK/review_after_kill.json" || fail "reopening and closing changed review.json"
grep "frame times" "$WORK/gui2.log"
echo "PASS: window $LO..0.92, x03 rejected, undo/redo, kill -9 safe, restored, closed"
