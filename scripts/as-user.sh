#!/usr/bin/env bash
# Runs a test binary as an unprivileged user (nobody) when run as root: root ignores file
# permissions, so the tests of unreadable inputs and read-only output folders only bind a user.
# Exit 77 (CTest: skipped) when not root (the test ran as this user already) or when root
# cannot hand the test to nobody (no setpriv, or a folder on its path closed to others).
set -euo pipefail
if [[ $# -lt 1 || ! -x $1 ]]; then
  echo "as-user: expected an executable test binary, got '${1:-}'" >&2
  exit 1
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "as-user: not root; the test already ran as this user; skipped"
  exit 77
fi
if ! command -v setpriv > /dev/null || ! id nobody > /dev/null 2>&1; then
  echo "as-user: setpriv or user nobody is missing; skipped"
  exit 77
fi
command=("$(realpath "$1")" "${@:2}")
as_nobody=(setpriv --reuid="$(id -u nobody)" --regid="$(id -g nobody)" --clear-groups --)
if ! "${as_nobody[@]}" test -x "${command[0]}"; then
  echo "as-user: user nobody cannot run ${command[0]} (a folder on its path is closed to others); skipped"
  exit 77
fi
cd /tmp
exec "${as_nobody[@]}" env TMPDIR=/tmp HOME=/tmp "${command[@]}"
