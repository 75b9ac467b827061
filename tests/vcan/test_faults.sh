#!/usr/bin/env bash
# Issue 4 point 5: the IMU goes silent for 1 s (the status must show it stale within 3 cycles,
# partial updates while it is gone, and full updates again after); then vcan0 is set down and
# up during the run, and then removed and created again. The firmware must survive, report
# (dropped sends, reopens) and resume sending. No timing is asserted beyond the gap's length
# and the firmware's own cycles in the recorded bus traffic; each cycle is judged on the frames
# it was given, so a slow user-mode Linux (the firmware then counts missed deadlines) cannot
# fail it, as one did while the test expected set shares of full and partial updates.
#
#   test_faults.sh BUILD [STEP_ON]   STEP_ON: the firmware's --step-on (default period); with
#                                    imu-or-timeout the steps in the IMU's silence are the timeout's
BUILD=$1
STEP_ON=${2:-period}
source "$(dirname "$0")/common.sh"

start_recorder "$WORK/bus.log" 0:0
"$FIRMWARE" --interface vcan0 --step-on "$STEP_ON" 2> "$WORK/firmware.txt" &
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
CYCLE = 0.010  # s, the firmware's period and the IMU's DBC cycle
# The firmware's cycles, each as its status frame with what reached the bus since the cycle
# before (from candump's times). User-mode Linux delays processes by tens of ms at times, the
# feeder and the firmware both (the firmware counts its missed deadlines), so each cycle is
# judged on what it was given, not on what a punctual feeder would have sent.
cycles, imu_times, new_speed, new_imu = [], [], False, False
for t, fid, data in frames(sys.argv[1]):
    if fid == IMU:
        imu_times.append(t)
        new_imu = True
    elif fid == SPEED:
        new_speed = True
    elif fid == STATUS and imu_times:
        s = dbccodec.decode(by_id[fid], data)
        cycles.append(dict(t=t, imu_age=t - imu_times[-1], new_speed=new_speed, new_imu=new_imu,
                           fresh=bool(int(s["Validity"]) & IMU_FRESH),
                           mode=MODES[int(s["UpdateMode"])]))
        new_speed = new_imu = False
# The gap: the longest time without an IMU frame. The feeder keeps to the wall clock (a late
# feeder skips periods rather than bursting), so it lasts the 1 s asked for, plus jitter.
gap_s, k = max((b - a, k) for k, (a, b) in enumerate(zip(imu_times, imu_times[1:])))
gap = [c for c in cycles if imu_times[k] < c["t"] < imu_times[k + 1]]
end = cycles.index(gap[-1]) + 1
# Stale within 3 cycles. The firmware's cycles keep to a 10 ms grid (a late one skips the
# deadlines it missed), so the fourth status frame after the last IMU frame is at least 30 ms
# after the cycle that read it, past the 25 ms stale limit, even if that frame reached the
# firmware only in the first.
late = gap[3:]
cycles_to_stale = next((k + 1 for k, c in enumerate(gap) if not c["fresh"]), None)
# During it: never a full update, and a partial one wherever a speed frame came in. After it:
# the IMU fresh again wherever an IMU frame came within 2 cycles, and a full update wherever
# both came in. "Wherever" allows for one race: a frame logged just before a status frame may
# have reached the firmware after its cycle read the bus (it is then fused in the next).
def share(rows, test):
    return sum(1 for c in rows if test(c)) / len(rows) if rows else float("nan")
with_speed = [c for c in late if c["new_speed"]]
after = cycles[end + 5:end + 60]
recent_imu = [c for c in after if c["imu_age"] <= 2 * CYCLE]
with_both = [c for c in after if c["new_speed"] and c["new_imu"]]
partial = share(with_speed, lambda c: c["mode"] == "partial")
fresh_after = share(recent_imu, lambda c: c["fresh"])
full_after = share(with_both, lambda c: c["mode"] == "full")
print(f"IMU gap: {gap_s:.3f} s, {len(gap)} cycles, IMU flagged stale in cycle {cycles_to_stale}; "
      f"in the {len(late)} after the third: IMU fresh in "
      f"{sum(c['fresh'] for c in late)}, full updates {sum(c['mode'] == 'full' for c in late)}, "
      f"partial in {partial:.0%} of the {len(with_speed)} with a speed frame; after it: IMU "
      f"fresh in {fresh_after:.0%} of the {len(recent_imu)} cycles with a recent IMU frame, "
      f"full in {full_after:.0%} of the {len(with_both)} with both")
ok = (0.95 <= gap_s <= 1.5 and len(late) >= 10
      and not any(c["fresh"] or c["mode"] == "full" for c in late)
      and len(with_speed) >= 5 and partial >= 0.5
      and len(recent_imu) >= 10 and fresh_after >= 0.9 and len(with_both) >= 10
      and full_after >= 0.5)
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
