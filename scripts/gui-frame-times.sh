#!/bin/bash
# Frame times of the window at 1600x1000 under Xvfb/llvmpipe on the bundled sample session, for
# what a technician does: reading (nothing moves), dragging the 3D camera, holding and moving
# the r/R lower slider, and stepping through the samples with N. Each phase runs in a fresh
# window with real X events (xdotool) and --frame-log; the figures are per frame, split by what
# VTK did in it (blit: cached images only; draft: the 3D view at half resolution; final: the
# full-resolution 3D image after the interaction; charts: the charts re-rendered).
#
#   scripts/gui-frame-times.sh [SPHERECAL_EXE]      (default build/release/app/spherecal)
#   SPHERECAL_FRAME_LOGS=DIR keeps each phase's --frame-log in DIR.
# Needs Xvfb and xdotool. Run it on an idle machine: the figures are wall times.
set -eu
cd "$(dirname "$0")/.."
EXE=${1:-build/release/app/spherecal}
WORK=$(mktemp -d /tmp/spherecal_frames.XXXXXX)
export DISPLAY=:${SPHERECAL_XVFB_DISPLAY:-98}
export XDG_CONFIG_HOME=$WORK/config
Xvfb "$DISPLAY" -screen 0 1600x1000x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
XVFB=$!
GUI=""
KEEP=${SPHERECAL_FRAME_LOGS:-}
trap '[ -n "$GUI" ] && kill "$GUI" 2>/dev/null; kill $XVFB 2>/dev/null; wait 2>/dev/null
      [ -n "$KEEP" ] && mkdir -p "$KEEP" && cp "$WORK"/*.log "$KEEP"/; rm -rf "$WORK"' EXIT
for _ in $(seq 50); do xdotool getmouselocation >/dev/null 2>&1 && break; sleep 0.1; done
cp -r resources/sample-session "$WORK/session"
rm -f "$WORK/session/review.json"

widget() {  # name -> "cx cy" from the layout file
  python3 -c "import json,sys; w=json.load(open('$WORK/layout.json'))['widgets']['$1']; print(int(w['cx']), int(w['cy']))"
}
start() {  # phase name
  rm -f "$WORK/layout.json" "$WORK/$1.log"
  "$EXE" gui "$WORK/session" --size 1600x1000 --layout-json "$WORK/layout.json" \
    --frame-log "$WORK/$1.log" >"$WORK/$1.out" 2>&1 &
  GUI=$!
  for _ in $(seq 100); do [ -s "$WORK/layout.json" ] && break; sleep 0.1; done
  sleep 1.5  # Shaders compiled, the first final image drawn.
  WID=$(xdotool search --pid "$GUI" 2>/dev/null | head -1)
  [ -n "$WID" ] && xdotool windowfocus "$WID" 2>/dev/null
  : >"$WORK/$1.log"  # Only the phase's own frames.
}
stop() {
  kill "$GUI" 2>/dev/null
  wait "$GUI" 2>/dev/null || true
  GUI=""
}
report() {  # phase name
  python3 - "$WORK/$1.log" "$1" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
def stats(ms):
    ms = sorted(ms)
    if not ms:
        return "-"
    return "%3d frames, median %5.1f ms, p95 %5.1f ms, max %5.1f ms" % (
        len(ms), ms[len(ms) // 2], ms[min(len(ms) - 1, len(ms) * 95 // 100)], ms[-1])
print("%-8s all     %s" % (sys.argv[2], stats([float(r[0]) for r in rows])))
for kind in sorted({r[1] for r in rows}):
    sel = [r for r in rows if r[1] == kind]
    parts = ""
    if all(len(r) >= 8 for r in sel):
        med = lambda k: sorted(float(r[k]) for r in sel)[len(sel) // 2]
        parts = "  (median ui %.1f, vtk %.1f, imgui %.1f, swap %.1f ms; %.0fk px in %.0f boxes)" % tuple(
            med(k) for k in range(2, 8))
    print("%-8s %-7s %s%s" % ("", kind, stats([float(r[0]) for r in sel]), parts))
PY
}

start idle
sleep 5
stop
report idle

start drag
read -r X Y < <(widget view.3d)
xdotool mousemove "$X" "$Y"
sleep 0.2
xdotool mousedown 1
for i in $(seq 120); do
  xdotool mousemove $((X - 150 + (i * 5) % 300)) $((Y - 40 + (i * 3) % 80))
  sleep 0.03
done
xdotool mouseup 1
sleep 1
stop
report drag

start slider
xdotool mousemove $(widget window.apply)
sleep 0.3
xdotool click 1
sleep 1
read -r X Y < <(widget window.lo_slider)
xdotool mousemove "$X" "$Y"
sleep 0.2
xdotool mousedown 1
for i in $(seq 80); do
  xdotool mousemove $((X - 60 + (i * 3) % 120)) "$Y"
  sleep 0.04
done
xdotool mouseup 1
sleep 1
stop
report slider

start step
for i in $(seq 30); do
  xdotool key n
  sleep 0.1
done
sleep 1
stop
report step
