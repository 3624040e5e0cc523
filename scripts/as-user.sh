#!/usr/bin/env bash
# Runs a command as an unprivileged user (nobody) when run as root, as itself otherwise: root
# ignores file permissions, so the tests of unreadable inputs and read-only output folders only
# bind a user. Exit 77 (CTest: skipped) when root cannot hand the command to nobody, e.g. a
# build folder that nobody cannot reach.
set -euo pipefail
if [[ $(id -u) -ne 0 ]]; then
  exec "$@"
fi
command=("$(realpath "$1")" "${@:2}")
as_nobody=(setpriv --reuid=nobody --regid=nogroup --clear-groups --reset-env --)
if ! "${as_nobody[@]}" test -x "${command[0]}"; then
  echo "as-user: user nobody cannot run ${command[0]} (a folder on its path is closed to others); skipped"
  exit 77
fi
cd /tmp
exec "${as_nobody[@]}" env TMPDIR=/tmp HOME=/tmp "${command[@]}"
