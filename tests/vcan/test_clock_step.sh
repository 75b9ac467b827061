#!/usr/bin/env bash
# The realtime clock stepped back while frames wait in the firmware's socket (as NTP or a user
# may step it). SocketCAN stamps frames on CLOCK_REALTIME and the firmware moves the stamps onto
# CLOCK_MONOTONIC when it reads them: mapped after the step, a frame that came before it looks
# as if it had come in the future. The firmware must still see the IMU go stale once its frames
# stop. The test stops the firmware (SIGSTOP), lets the feeder's last half second queue up,
# steps the clock 30 s back, and lets it run again. Only inside user-mode Linux, whose clock is
# its own: natively it would step the host's.
#
#   test_clock_step.sh BUILD   exits 77 (ctest: skipped) outside user-mode Linux
BUILD=$1
source "$(dirname "$0")/common.sh"
if [ "${VSE_IN_UML:-0}" != 1 ]; then
  echo "not run: stepping the clock here would step this machine's own"
  exit 77
fi

start_recorder "$WORK/bus.log" 200:700
"$FIRMWARE" --interface vcan0 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 0.5
$CLIENT feed --duration 1.5 &
feeder=$!
sleep 1.0
kill -STOP "$fw"
wait "$feeder"                   # its last 0.5 s now waits in the firmware's socket
date -s "-30 seconds" > /dev/null
kill -CONT "$fw"
sleep 1.0
stop "$fw"
cat "$WORK/firmware.txt"

# The status frames in the order candump logged them; the step is where candump's own (realtime)
# stamps go back. The frames that waited are read after it, stamped then (fresh for 2.5 cycles),
# and nothing comes after them: the IMU may be fresh in a few status frames after the step, no
# more. Stamped 30 s ahead, as they were, they kept it fresh in every one.
rc=0
$PY - "$WORK/bus.log" "$DBC" "$ROOT/tools/dbc" <<'PYEOF' || rc=$?
import sys
sys.path.insert(0, sys.argv[3])
import dbccodec
from candump_decode import frames
by_name, by_id = dbccodec.load(sys.argv[2])
STATUS, IMU_FRESH = by_name["VSE_STATUS"].id, 1 << 2
rows = [(t, bool(int(dbccodec.decode(by_id[fid], data)["Validity"]) & IMU_FRESH))
        for t, fid, data in frames(sys.argv[1]) if fid == STATUS]
step = next((k for k in range(1, len(rows)) if rows[k][0] < rows[k - 1][0] - 20), None)
if step is None:
    print(f"no step back in candump's times among {len(rows)} status frames")
    sys.exit(1)
after = [fresh for _, fresh in rows[step:]]
print(f"{step} status frames before the step, {len(after)} after; the IMU fresh in "
      f"{sum(after)} of those after it")
sys.exit(0 if step >= 50 and len(after) >= 50 and sum(after) <= 10 else 1)
PYEOF
check "after a 30 s step back of the clock the IMU goes stale once its frames stop" test "$rc" -eq 0
check "every received frame accounted for" grep -q 'balanced=yes' "$WORK/firmware.txt"
finish
