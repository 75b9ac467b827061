# Shared by the vcan tests (sourced). Expects BUILD (the build directory) to be set.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
FIRMWARE="$BUILD/firmware/vse-firmware"
SIM="$BUILD/tools/vse-sim"
DBC="$ROOT/firmware/protocol/vse.dbc"
PY=/usr/bin/python3
CLIENT="$PY $ROOT/tests/vcan/vse_client.py"
DECODE="$PY $ROOT/tools/dbc/candump_decode.py $DBC"
WORK=$(mktemp -d /tmp/vse-vcan.XXXXXX)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT
failures=0
check() {  # check "description" command...
  local what=$1
  shift
  if "$@"; then echo "ok   $what"; else echo "FAIL $what"; failures=$((failures + 1)); fi
}
# The value of one counter from the firmware's exit summary.
counter() { tr ' ' '\n' < "$1" | sed -n "s/^$2=//p"; }
# Sends SIGINT (or the signal given) and waits until the process has exited, at most 10 s.
stop() {
  kill "-${2:-INT}" "$1"
  for _ in $(seq 100); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.1; done
  echo "process $1 did not end on SIG${2:-INT}" >&2
  return 1
}
# Starts candump recording vcan0 through FILTER (e.g. 200:700) into FILE, with a 1 MiB receive
# queue, and returns once it records: until then it sends a probe frame (id 0x20F, no vse
# message; the decoders skip it) every 0.1 s, for at most 10 s. Started blind, candump once
# missed one VSE_VELOCITY of 6,202 under a user-mode kernel short of CPU, most likely the first:
# it began recording after the firmware's first frame.
start_recorder() {
  local file=$1 filter=$2
  stdbuf -oL candump -r 1048576 -L "vcan0,$filter" > "$file" &
  PIDS+=($!)
  for _ in $(seq 100); do
    cansend vcan0 20F#00
    sleep 0.1
    if grep -q ' 20F#00' "$file"; then return 0; fi
  done
  echo "candump did not start recording within 10 s" >&2
  return 1
}
finish() {
  if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
  echo "all checks passed"
}
