#!/usr/bin/env bash
# The main job on the bundled sample session, from a fresh Debian 12 machine: installs the
# packages, builds, calibrates and renders the PNG report. Outputs go to out/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out}"
bash scripts/install-deps.sh
bash scripts/build.sh release
mkdir -p "$out"
spherecal=build/release/app/spherecal
"$spherecal" check resources/sample-session
"$spherecal" calibrate resources/sample-session -o "$out/result.json" \
  --opencv-yaml "$out/hand_eye.yaml" --samples-csv "$out/samples.csv"
"$spherecal" report resources/sample-session --result "$out/result.json" -o "$out/report.png" --outliers 6
echo "run-sample: results in $out/ (result.json, hand_eye.yaml, samples.csv, report.png, report-outliers.png)"
