#!/bin/bash
# The window driven as a technician would, with real X input events under Xvfb (xdotool): turn
# the r/R window on and move its lower slider, untick a sample, Ctrl+Z, Ctrl+Shift+Z, type a 1σ
# target (the verdict fails: an export asks first, cancel, confirm) and clear it, hover and
# click a centre glyph in 3D, click a sample in the ΔD chart, export result.json, YAML and the
# report PNG (which must hold those decisions), then kill -9; review.json must hold exactly the
# decisions. Reopen: they are restored; Ctrl+Q; open again from the recent list.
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
# 4b. Type a 1σ target the result cannot meet: saved, and the verdict fails; 0 again: none.
V0=$(layout value solve.verdict)
[ -n "$V0" ] && [ "$V0" != fail ] || fail "the verdict before a target is '$V0'"
read -r X Y <<<"$(layout widget solve.target_mm)"
click "$X" "$Y"
xdotool key ctrl+a; xdotool type --delay 40 "0.001"; xdotool key Return
for _ in $(seq 60); do [ "$(review 'j.get("target") and j["target"]["mm"]')" = "0.001" ] && break; sleep 0.05; done
[ "$(review 'j.get("target") and j["target"]["mm"]')" = "0.001" ] || fail "the typed target is not in review.json"
wait_value solve.verdict fail || fail "a 0.001 mm target left the verdict at '$(layout value solve.verdict)'"
# 4c. Exporting the failing result asks first: cancel writes nothing, confirming writes it.
rm -f "$WORK/result.json"
read -r X Y <<<"$(layout widget solve.export_json)"
click "$X" "$Y"
wait_value solve.pending_export result.json || fail "exporting a failed result did not ask"
[ -e "$WORK/result.json" ] && fail "a failed result was exported without confirmation"
read -r X Y <<<"$(layout widget solve.cancel_export)"
click "$X" "$Y"
wait_value solve.pending_export "" || fail "cancel did not close the question (cancel at $X $Y; $(python3 -c "import json; j=json.load(open('$LAYOUT')); print({k: v for k, v in j['widgets'].items() if 'export' in k})"))"
sleep 0.3
[ -e "$WORK/result.json" ] && fail "cancel exported the failed result"
read -r X Y <<<"$(layout widget solve.export_json)"
click "$X" "$Y"
wait_value solve.pending_export result.json || fail "the second export of a failed result did not ask"
read -r X Y <<<"$(layout widget solve.confirm_export)"
click "$X" "$Y"
for _ in $(seq 100); do [ -s "$WORK/result.json" ] && break; sleep 0.1; done
python3 -c "import json,sys; sys.exit(json.load(open('$WORK/result.json'))['verdict']['level'] != 'fail')" ||
  fail "confirming did not export the failed result"
rm -f "$WORK/result.json"
read -r X Y <<<"$(layout widget solve.target_mm)"  # The failing verdict's banner is taller.
click "$X" "$Y"
xdotool key ctrl+a; xdotool type --delay 40 "0"; xdotool key Return
for _ in $(seq 60); do [ "$(review 'j.get("target")')" = "None" ] && break; sleep 0.05; done
[ "$(review 'j.get("target")')" = "None" ] || fail "a 0 target is not saved as none"
wait_value solve.verdict "$V0" || fail "without a target the verdict is '$(layout value solve.verdict)', not '$V0'"
# 5. Hover the centre glyph that stands farthest from the others: the tooltip names it.
G=$(python3 - "$LAYOUT" <<'PY'
import json, math, sys
w = json.load(open(sys.argv[1]))["widgets"]
g = {k[len("glyph."):]: (v["cx"], v["cy"]) for k, v in w.items() if k.startswith("glyph.")}
def gap(k):
    return min(math.hypot(g[k][0] - g[o][0], g[k][1] - g[o][1]) for o in g if o != k)
print(max(g, key=gap) if len(g) > 1 else "")
PY
)
[ -n "$G" ] || fail "no centre glyphs in the layout"
read -r X Y <<<"$(layout widget "glyph.$G")"
xdotool mousemove "$X" "$Y"
wait_value hovered "$G" || fail "hovering glyph $G shows '$(layout value hovered)'"
python3 -c "import json,sys; sys.exit('tooltip' not in json.load(open('$LAYOUT'))['widgets'])" ||
  fail "no tooltip over glyph $G"
# 6. Click it: selected everywhere (the review panel names it).
click "$X" "$Y"
wait_value selected "$G" || fail "clicking glyph $G selected '$(layout value selected)'"
wait_value review.selected "$G" || fail "the review panel does not show $G"
# 7. Click another sample's column in the ΔD chart.
H=y07; [ "$G" = y07 ] && H=y08
read -r X Y <<<"$(layout widget "delta_d.$H")"
click "$X" "$Y"
wait_value selected "$H" || fail "clicking $H in the ΔD chart selected '$(layout value selected)'"
# 8. Export result.json, the OpenCV YAML and the report PNG (default folder: beside the session).
EXPORT=$WORK
rm -f "$EXPORT/result.json" "$EXPORT/hand_eye.yaml" "$EXPORT/report.png"
for button in export_json export_yaml export_png; do
  read -r X Y <<<"$(layout widget "solve.$button")"
  click "$X" "$Y"
done
for f in result.json hand_eye.yaml report.png; do
  for _ in $(seq 100); do [ -s "$EXPORT/$f" ] && break; sleep 0.1; done
  [ -s "$EXPORT/$f" ] || fail "export did not write $f"
done
python3 - "$EXPORT/result.json" "$LO" <<'PY' || fail "exported result.json does not hold the decisions"
import json, sys
r = json.load(open(sys.argv[1]))
lo = float(sys.argv[2])
status = {s["id"]: s["status"] for s in r["samples"]}
assert status["x03"] == "rejected", status["x03"]
for s in r["samples"]:
    if s["id"] != "x03" and status[s["id"]] == "used":
        assert lo - 1e-9 <= s["r_over_R"] <= 0.92 + 1e-9, s
assert r["window"] == [lo, 0.92] or abs(r["window"][0] - lo) < 1e-9, r["window"]
PY
python3 -c "
import sys
d = open('$EXPORT/report.png', 'rb').read(24)
assert d[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
w, h = int.from_bytes(d[16:20], 'big'), int.from_bytes(d[20:24], 'big')
assert (w, h) == (1920, 1080), (w, h)
" || fail "report.png is not a 1920x1080 PNG"
grep -q "R_cam2gripper" "$EXPORT/hand_eye.yaml" || fail "hand_eye.yaml has no R_cam2gripper"
# The command line, given the window's review.json, computes the very result that was exported.
"$EXE" calibrate "$SESSION" --review "$REVIEW" -o "$WORK/cli_result.json" >"$WORK/cli.log" 2>&1 ||
  fail "calibrate --review: $(tail -1 "$WORK/cli.log")"
python3 - "$EXPORT/result.json" "$WORK/cli_result.json" <<'PY' || fail "calibrate --review differs from the export"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert [s["status"] for s in a["samples"]] == [s["status"] for s in b["samples"]]
def flat(v):
    if isinstance(v, dict):
        return [x for k in sorted(v) for x in flat(v[k])]
    if isinstance(v, list):
        return [x for e in v for x in flat(e)]
    return [v]
for x, y in zip(flat(a["hand_eye"]), flat(b["hand_eye"])):
    if isinstance(x, float) or isinstance(y, float):
        assert abs(x - y) <= 1e-9 * max(1.0, abs(x)), (x, y)
    else:
        assert x == y, (x, y)
PY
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

# Without a session: the recent list offers it; clicking it opens it with its decisions.
rm -f "$LAYOUT"
"$EXE" gui --size 1600x1000 --layout-json "$LAYOUT" >"$WORK/gui3.log" 2>&1 &
GUI_PID=$!
for _ in $(seq 100); do [ -f "$LAYOUT" ] && break; sleep 0.05; done
for _ in $(seq 40); do
  python3 -c "import json,sys; sys.exit('session.recent.0' not in json.load(open('$LAYOUT'))['widgets'])" 2>/dev/null && break
  sleep 0.05
done
WID=$(xdotool search --pid "$GUI_PID" 2>/dev/null | head -1)
[ -n "$WID" ] && xdotool windowfocus "$WID" 2>/dev/null
read -r X Y <<<"$(layout widget session.recent.0)" || fail "no recent list"
[ "$(layout value status.hints)" = "no session" ] || fail "the empty window offers session keys"
click "$X" "$Y"
wait_value status.x03 rejected || fail "opening from the recent list"
wait_value status.hints session || fail "the opened session's keys are not offered"
xdotool key ctrl+q
for _ in $(seq 100); do kill -0 "$GUI_PID" 2>/dev/null || break; sleep 0.05; done
wait "$GUI_PID"; RC=$?; GUI_PID=""
[ "$RC" = 0 ] || fail "the window opened from the recent list exited with $RC"
echo "PASS: window $LO..0.92, x03 rejected, undo/redo, hover+click $G, chart click $H, exports," \
  "kill -9 safe, restored, closed, reopened from the recent list"
