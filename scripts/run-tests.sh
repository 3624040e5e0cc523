#!/usr/bin/env bash
# Every test, from a fresh Debian 12 machine: installs the packages, builds the release preset
# and runs all tests through ctest, then builds the asan preset (ASan + UBSan) and runs the unit
# tests again under the sanitizers (all but the long studies and the Xvfb window test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh release
# Rendering tests must work without a display.
env -u DISPLAY ctest --preset release -j2
bash scripts/build.sh asan
# The long studies and the real-window (Xvfb) test run in the release pass only.
env -u DISPLAY ctest --preset asan -j2 -LE "long|xvfb"
# libFuzzer targets of tests/fuzz/ (clang-14, ASan + UBSan, core only): regressions and seeds
# replayed, then 30 s of fuzzing per target, two at a time.
bash scripts/fuzz.sh 30
# The window's background solver thread under ThreadSanitizer (core + that test only): any data
# race fails.
bash scripts/build.sh tsan
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" build/tsan/spherecal_solver_test
