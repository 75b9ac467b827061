#!/usr/bin/env bash
# Issue 4 point 2: canplayer replays a simulated double lane change onto vcan0 while
# vse-firmware runs on it (one step per IMU frame) and candump records the bus. The estimate
# frames on the bus must equal, bit for bit, those of the offline replay of the same log; the
# sideslip decoded from the bus is compared with the simulation's truth, and the time from each
# IMU frame to its estimate on the bus is reported (not judged: user-mode Linux's timing is the
# host's).
BUILD=$1
source "$(dirname "$0")/common.sh"

"$SIM" --maneuver dlc --mu 0.8 --seed 3 --output "$WORK/dlc.csv" --candump "$WORK/dlc.log"
"$FIRMWARE" --replay "$WORK/dlc.log" --step-on imu --output "$WORK/offline.log" --quiet

# A 1 MiB receive queue, and time to drain it before candump is stopped: on a slow host,
# user-mode Linux once ran candump late enough to lose 7 of 6,003 estimate frames.
start_recorder "$WORK/live.log" 200:700,101:7FF
"$FIRMWARE" --interface vcan0 --step-on imu 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 1
canplayer -I "$WORK/dlc.log"
sleep 1
stop "$fw"
sleep 2
kill -INT "${PIDS[0]}" 2>/dev/null || true
cat "$WORK/firmware.txt"

estimates() { grep -E ' 20[012]#' "$1" | awk '{print $3}'; }
estimates "$WORK/offline.log" > "$WORK/offline.frames"
estimates "$WORK/live.log" > "$WORK/live.frames"
echo "estimate frames: offline $(wc -l < "$WORK/offline.frames"), live $(wc -l < "$WORK/live.frames")"
check "the live run sent every estimate frame the offline run did" \
  test "$(wc -l < "$WORK/live.frames")" -eq "$(wc -l < "$WORK/offline.frames")"
check "live and offline estimate frames are bit-identical" \
  cmp -s "$WORK/offline.frames" "$WORK/live.frames"
check "every received frame accounted for" grep -q 'balanced=yes' "$WORK/firmware.txt"
# The firmware asks for a 1 MiB receive queue (SocketCanBus); as root here, the kernel grants it,
# and reports it doubled for its bookkeeping.
queue=$(sed -n 's/^vse-firmware: vcan0: receive queue \([0-9]*\) B$/\1/p' "$WORK/firmware.txt")
check "the firmware's receive queue is 1 MiB ($queue B granted)" test "${queue:-0}" -ge 1048576
check "no frame rejected" test "$(counter "$WORK/firmware.txt" rejected)" -eq 0

$DECODE "$WORK/live.log" --message VSE_VELOCITY > "$WORK/velocity.csv"
rc=0
$PY - "$WORK/dlc.csv" "$WORK/velocity.csv" <<'PYEOF' || rc=$?
import csv, math, sys
truth = [float(r["beta_true"]) for r in csv.DictReader(open(sys.argv[1]))]
est = [float(r["Sideslip"]) for r in csv.DictReader(open(sys.argv[2]))]
n = min(len(truth), len(est))
rmse = math.sqrt(sum((est[i] - truth[i]) ** 2 for i in range(n)) / n)
print(f"beta RMSE from the bus against the simulation's truth: {rmse:.3e} rad over {n} steps")
sys.exit(0 if n > 1900 and rmse < 2e-3 else 1)
PYEOF
check "beta RMSE computed from the bus" test "$rc" -eq 0

# The firmware waits on the socket (SocketCanBus::waitForFrame), so it steps as the IMU frame
# arrives; polling every millisecond, it took 0.56-0.94 ms at the median (docs/firmware.md).
$PY - "$WORK/live.log" <<'PYEOF'
import statistics, sys
imu, latency = None, []
for line in open(sys.argv[1]):
    stamp, _, frame = line.split()
    if frame.startswith("101#"):
        imu = float(stamp[1:-1])
    elif frame.startswith("200#") and imu is not None:
        latency.append((float(stamp[1:-1]) - imu) * 1e6)
        imu = None
latency.sort()
print(f"IMU frame to VSE_VELOCITY on the bus: median {statistics.median(latency):.0f} us, "
      f"95th percentile {latency[int(0.95 * len(latency))]:.0f} us, max {latency[-1]:.0f} us "
      f"({len(latency)} frames)")
PYEOF
finish
