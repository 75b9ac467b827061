#!/usr/bin/env bash
# Issue 4 point 5: the IMU goes silent for 1 s (the status must show it stale within 3 cycles,
# partial updates while it is gone, and full updates again after); then vcan0 is set down and
# up during the run, and then removed and created again. The firmware must survive, report
# (dropped sends, reopens) and resume sending. No timing is asserted beyond counting the
# firmware's own cycles in the recorded bus traffic.
BUILD=$1
source "$(dirname "$0")/common.sh"

candump -D -L vcan0 > "$WORK/bus.log" &
PIDS+=($!)
"$FIRMWARE" --interface vcan0 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 0.5
$CLIENT feed --duration 4 --imu-gap 1.5 2.5
kill -INT "${PIDS[0]}"

rc=0
$PY - "$WORK/bus.log" "$DBC" "$ROOT/tools/dbc" <<'PYEOF' || rc=$?
import sys
sys.path.insert(0, sys.argv[3])
import dbccodec
from candump_decode import frames
by_name, by_id = dbccodec.load(sys.argv[2])
IMU, STATUS, SPEED = by_name["VSE_IMU"].id, by_name["VSE_STATUS"].id, by_name["VSE_SPEED"].id
IMU_FRESH, MODES = 1 << 2, {0: "full", 1: "partial", 2: "predict-only", 3: "not stepped"}
events = []  # ("imu",) or ("status", validity, mode) in bus order
for t, fid, data in frames(sys.argv[1]):
    if fid == IMU:
        events.append(("imu",))
    elif fid == SPEED:
        events.append(("speed",))
    elif fid == STATUS:
        s = dbccodec.decode(by_id[fid], data)
        events.append(("status", int(s["Validity"]), int(s["UpdateMode"])))
# The longest run of status frames with no IMU frame between them, after the first IMU frame
# and before the last: the gap.
first_imu = next(i for i, e in enumerate(events) if e[0] == "imu")
last_imu = max(i for i, e in enumerate(events) if e[0] == "imu")
best, run, start = (0, 0), 0, 0
for i, e in enumerate(events[:last_imu]):
    if i < first_imu:
        continue
    if e[0] == "imu":
        run = 0
        start = i + 1
    elif e[0] == "status":
        run += 1
        if run > best[0]:
            best = (run, start)
n, first = best
end = first
while n > 0:
    end += 1
    n -= events[end - 1][0] == "status"
gap = [e for e in events[first:end] if e[0] == "status"]
n = len(gap)
# The silence starts where the first missing IMU frame was due: the feeder sends steering,
# speed, IMU each 10 ms, so at the first speed frame after the last IMU frame. Count the
# firmware's cycles (status frames) from there until one says the IMU is stale.
silent = next(i for i in range(first, end) if events[i][0] == "speed")
cycles_to_stale = next((k + 1 for k, e in enumerate(
    e for e in events[silent:end] if e[0] == "status") if not e[1] & IMU_FRESH), None)
# Modes during the gap (after it is detected) and after it. A cycle fuses only samples that
# are new since the last step, so under scheduling jitter some cycles see no new speed (or
# IMU) frame: predict-only (or partial) cycles are expected, full updates during the gap not.
def share(rows, mode):
    return sum(1 for e in rows if MODES[e[2]] == mode) / max(len(rows), 1)
during = gap[5:]
after = [e for e in events[end:] if e[0] == "status"][5:60]
print(f"IMU gap: {n} cycles without an IMU frame; IMU flagged stale in cycle {cycles_to_stale} "
      f"of the silence; during it: partial {share(during, 'partial'):.0%}, full "
      f"{share(during, 'full'):.0%}; after it: full {share(after, 'full'):.0%}, IMU fresh in "
      f"{sum(1 for e in after if e[1] & IMU_FRESH)}/{len(after)} cycles")
# User-mode Linux delays processes by tens of ms at times (the firmware counts the missed
# deadlines), so the shares are loose; the IMU is never fused during the gap, whatever the timing.
fresh_after = sum(1 for e in after if e[1] & IMU_FRESH) / max(len(after), 1)
ok = (50 <= n <= 150 and cycles_to_stale is not None and cycles_to_stale <= 3
      and share(during, "full") == 0 and share(during, "partial") >= 0.5
      and after and fresh_after >= 0.8 and share(after, "full") >= 0.5)
sys.exit(0 if ok else 1)
PYEOF
check "IMU silence: stale within 3 cycles, partial updates, full updates after" test "$rc" -eq 0

echo "--- link down and up"
candump -D -L vcan0,200:700 > "$WORK/down.log" &
dump=$!
PIDS+=($dump)
$CLIENT feed --duration 4 &
feeder=$!
PIDS+=($feeder)
sleep 1
ip link set vcan0 down
sleep 1
ip link set vcan0 up
sleep 1.5
check "the firmware survived the link going down" kill -0 "$fw"
lines_before=$(wc -l < "$WORK/down.log")
sleep 0.5
check "output frames resumed after the link came up" test "$(wc -l < "$WORK/down.log")" -gt "$lines_before"
wait "$feeder" || true
kill -INT "$dump" || true

echo "--- interface removed and created again"
$CLIENT feed --duration 4 &
feeder=$!
PIDS+=($feeder)
sleep 1
ip link delete vcan0
sleep 1
ip link add dev vcan0 type vcan
ip link set up vcan0
candump -L vcan0,200:700 > "$WORK/readded.log" &
PIDS+=($!)
sleep 1.5
check "the firmware survived the interface's removal" kill -0 "$fw"
check "output frames on the new interface" test "$(wc -l < "$WORK/readded.log")" -gt 20
wait "$feeder" || true
stop "$fw"
cat "$WORK/firmware.txt"
f="$WORK/firmware.txt"
check "sends while down were dropped and counted" test "$(counter "$f" send_dropped)" -gt 0
check "the interface was reopened" test "$(counter "$f" bus_reopens)" -ge 1
check "every received frame accounted for" grep -q 'balanced=yes' "$f"
finish
