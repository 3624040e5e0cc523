#!/usr/bin/env bash
# Regenerates screenshots/ from the bundled sample session with the release build: the report
# page, its outlier gallery and one off-screen frame of the operator's window. No display needed.
set -euo pipefail
cd "$(dirname "$0")/.."
spherecal=build/release/app/spherecal
[ -x "$spherecal" ] || bash scripts/build.sh release
session=resources/sample-session
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
env -u DISPLAY "$spherecal" report "$session" -o "$tmp/report.png" --outliers 6
env -u DISPLAY "$spherecal" report "$session" --window paper -o "$tmp/report-paper-window.png"
env -u DISPLAY "$spherecal" gui "$session" --screenshot "$tmp/gui.png" --size 1600x1000 --select y05
mkdir -p screenshots
cp "$tmp"/*.png screenshots/
ls -l screenshots/
