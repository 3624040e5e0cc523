#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ (preset fuzz: clang-14, ASan + UBSan, core only),
# replays every regression input and raw seed once (ctest), then fuzzes each target for SECONDS
# (default 30), FUZZ_JOBS at a time (default 2), from the seeds of tests/ copied to a scratch
# folder build/fuzz/run/TARGET/ (tests/ is never written). Fails on any crash, sanitizer report,
# leak, timeout or broken invariant, naming the saved input.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (targets: see TARGETS below)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
jobs="${FUZZ_JOBS:-2}"
TARGETS=(session profile_csv profile_filestorage profile_import_csv pose_fanuc pose_kuka pose_abb
  pose_ur pose_csv)
if [ $# -gt 0 ]; then TARGETS=("$@"); fi

declare -A DICT=(
  [session]=session [profile_csv]=profile_csv [profile_filestorage]=filestorage
  [profile_import_csv]=profile_csv [pose_fanuc]=fanuc [pose_kuka]=kuka [pose_abb]=abb
  [pose_ur]=ur [pose_csv]=pose_csv
)

# clang-14 and its runtime libraries (libFuzzer, sanitizers); install-deps.sh does not list them.
missing=()
for p in clang-14 libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz.sh: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
export ASAN_OPTIONS="${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
# Regression inputs (tests/fuzz/regressions/TARGET/) and raw seed files, each run once.
ctest --preset fuzz -j"$jobs"

bin=build/fuzz/tests/fuzz
run=build/fuzz/run
fixtures=tests/fixtures/import

# Copies files into a corpus folder, named by content (duplicates collapse).
add_seeds() {
  local dest="$1"
  shift
  local f
  for f in "$@"; do
    [ -f "$f" ] && [ ! -L "$f" ] || continue
    local sum
    sum="$(sha1sum <"$f" 2>/dev/null | cut -c1-40)" || continue
    cp "$f" "$dest/$sum" 2>/dev/null || true
  done
}

# The session target's input: session.json, then 0x1E + each profile (see session_fuzz.cc).
add_session_seeds() {
  local dest="$1" case_dir tmp
  tmp="$(mktemp)"
  for case_dir in tests/corpus/*/session resources/sample-session; do
    [ -f "$case_dir/session.json" ] || continue
    add_seeds "$dest" "$case_dir/session.json"
    cp "$case_dir/session.json" "$tmp" 2>/dev/null || continue
    local profiles=("$case_dir"/profiles/*.csv)
    if [ "$case_dir" = resources/sample-session ]; then profiles=("${profiles[0]}"); fi
    local p
    for p in "${profiles[@]}"; do
      [ -f "$p" ] && [ ! -L "$p" ] || continue
      printf '\x1e' >>"$tmp"
      cat "$p" >>"$tmp" 2>/dev/null || true
    done
    add_seeds "$dest" "$tmp"
  done
  rm -f "$tmp"
}

seed() {
  local t="$1" dest="$2" c=tests/corpus
  shopt -s nullglob
  case "$t" in
    session) add_session_seeds "$dest" ;;
    profile_csv)
      add_seeds "$dest" $c/*/session/profiles/*.csv resources/sample-session/profiles/x0*.csv \
        $fixtures/profile*.csv ;;
    profile_filestorage)
      add_seeds "$dest" $fixtures/profile*.yaml $fixtures/profile*.yml $fixtures/profile*.xml \
        $c/*/input/profiles/*.{yaml,yml,xml,json} $c/_valid/*/input/profiles/*.{yaml,yml,xml,json} ;;
    profile_import_csv)
      add_seeds "$dest" $fixtures/profile*.csv $c/*/input/profiles/*.csv \
        $c/_valid/*/input/profiles/*.csv resources/sample-session/profiles/x01.csv ;;
    pose_fanuc) add_seeds "$dest" $fixtures/*.ls $c/*/input/*.ls $c/_valid/*/input/*.ls ;;
    pose_kuka) add_seeds "$dest" $fixtures/*.dat $c/*/input/*.dat $c/_valid/*/input/*.dat ;;
    pose_abb) add_seeds "$dest" $fixtures/*.mod $c/*/input/*.mod $c/_valid/*/input/*.mod ;;
    pose_ur)
      add_seeds "$dest" $fixtures/*.script $fixtures/ur_* $c/*/input/*.script \
        $c/_valid/*/input/*.script ;;
    pose_csv)
      add_seeds "$dest" $fixtures/*.csv $fixtures/*.txt $fixtures/poses.unknown $c/*/input/*.csv \
        $c/_valid/*/input/*.csv ;;
  esac
  add_seeds "$dest" tests/fuzz/seeds/"$t"/* tests/fuzz/regressions/"$t"/*
  shopt -u nullglob
}

fuzz_one() {
  local t="$1" dir="$run/$1"
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  seed "$t" "$dir/corpus"
  "$bin/${t}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -dict="tests/fuzz/dict/${DICT[$t]}.dict" \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" >"$dir/log" 2>&1
}

start=$SECONDS
declare -A PID_OF=() STATUS=()
running=0
for t in "${TARGETS[@]}"; do
  [ -n "${DICT[$t]:-}" ] || { echo "fuzz.sh: unknown target '$t'" >&2; exit 1; }
  if [ "$running" -ge "$jobs" ]; then
    wait -n -p done_pid && rc=0 || rc=$?
    for n in "${!PID_OF[@]}"; do [ "${PID_OF[$n]}" = "$done_pid" ] && STATUS[$n]=$rc; done
    running=$((running - 1))
  fi
  echo "fuzz.sh: $t for ${seconds}s"
  fuzz_one "$t" &
  PID_OF[$t]=$!
  running=$((running + 1))
done
for t in "${TARGETS[@]}"; do
  if [ -z "${STATUS[$t]:-}" ]; then
    wait "${PID_OF[$t]}" && STATUS[$t]=0 || STATUS[$t]=$?
  fi
done

failed=0
printf '%-20s %12s %8s %7s %6s  %s\n' target executions exec/s corpus cov result
for t in "${TARGETS[@]}"; do
  log="$run/$t/log"
  [ -f "$log" ] || echo "fuzz.sh: $t did not start" >"$log"
  mkdir -p "$run/$t/corpus" "$run/$t/artifacts"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  corpus=$(find "$run/$t/corpus" -type f | wc -l)
  result=ok
  if [ "${STATUS[$t]}" -ne 0 ] || [ -n "$(ls -A "$run/$t/artifacts")" ]; then
    result="FAILED (exit ${STATUS[$t]})"
    failed=1
  fi
  printf '%-20s %12s %8s %7s %6s  %s\n' "$t" "${execs:--}" "${rate:--}" "$corpus" "${cov:--}" "$result"
done
echo "fuzz.sh: fuzzing took $((SECONDS - start)) s"
if [ "$failed" -ne 0 ]; then
  for t in "${TARGETS[@]}"; do
    if [ "${STATUS[$t]}" -ne 0 ] || [ -n "$(ls -A "$run/$t/artifacts")" ]; then
      echo "=== $t: $run/$t/log (last lines)" >&2
      # From the first report line (sanitizer, UBSan, timeout, exception, invariant) on.
      grep -v -e '^#[0-9]' -e 'NEW_FUNC' "$run/$t/log" |
        sed -n '/ERROR\|runtime error\|ALARM\|terminate called\|invariant violated\|did not start/,$p' |
        head -45 >&2
      echo "=== $t: saved inputs (fix the cause, then add them to tests/fuzz/regressions/$t/):" >&2
      ls "$run/$t/artifacts" >&2
    fi
  done
  exit 1
fi
