#!/usr/bin/env bash
# Issue 4 point 4: bad frames sent with cansend while a feeder keeps the steering and IMU frames
# coming: wrong CRC, repeated counter, counter jump, wrong DLC, the "not available" value (the
# bus's NaN), an out-of-range value, an unknown id, an extended-id frame with a used id, a remote
# frame and error frames. Each must be rejected and counted under its reason, and the estimates
# must keep coming, finite. VSE_SPEED frames are sent by hand here so their counters are known.
# Run once with --all-ids (foreign frames reach the firmware and are counted) and once with the
# default exact-id kernel filters (foreign frames never reach it).
BUILD=$1
source "$(dirname "$0")/common.sh"

speed() { cansend vcan0 "$($CLIENT frame VSE_SPEED "$@")"; sleep 0.05; }

start_recorder "$WORK/out.log" 200:700
"$FIRMWARE" --interface vcan0 --all-ids 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 0.5
$CLIENT feed --duration 6 --no-speed &
PIDS+=($!)
sleep 1
speed --counter 0 --set VehicleSpeed=72                 # accepted
speed --counter 1 --set VehicleSpeed=72                 # accepted
speed --counter 1 --set VehicleSpeed=72                 # repeated
speed --counter 2 --set VehicleSpeed=72                 # accepted
speed --counter 9 --set VehicleSpeed=72                 # wrong sequence (jump of 7)
speed --counter 10 --set VehicleSpeed=72                # accepted (resynchronised)
speed --counter 11 --set VehicleSpeed=72 --bad-crc      # crc
speed --counter 11 --set VehicleSpeed=72 --dlc 6        # length
speed --counter 11 --raw VehicleSpeed=-32768            # invalid (SNA)
speed --counter 12 --set VehicleSpeed=325               # range (DBC maximum 320 km/h)
speed --counter 13 --set VehicleSpeed=72                # accepted
cansend vcan0 "$($CLIENT frame VSE_IMU --counter 3 --bad-crc)"   # crc
cansend vcan0 123#1122334455667788                      # unknown id
cansend vcan0 00000101#0011223344556677                 # extended id, a used id's value
cansend vcan0 101#R                                     # remote frame
cansend vcan0 20000040#0000000000000000                 # error frame: bus-off
sleep 0.2
cansend vcan0 20000100#0000000000000000                 # error frame: restarted
sleep 3
stop "$fw"
sleep 0.3
cat "$WORK/firmware.txt"
f="$WORK/firmware.txt"
for pair in crc=2 length=1 repeated=1 sequence=1 invalid=1 range=1 unknown_id=1 extended=1 \
            remote=1 error_frame=2; do
  check "rejected_${pair%=*} = ${pair#*=}" test "$(counter "$f" "rejected_${pair%=*}")" -eq "${pair#*=}"
done
check "every received frame accounted for" grep -q 'balanced=yes' "$f"
check "the bus-off and restart error frames were seen" test "$(counter "$f" bus_errors)" -ge 2
$DECODE "$WORK/out.log" --message VSE_VELOCITY > "$WORK/velocity.csv"
rc=0
$PY - "$WORK/velocity.csv" <<'PYEOF' || rc=$?
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
values = [float(r[k]) for r in rows for k in ("Vx", "Vy", "Sideslip") if r[k] != ""]
finite = all(math.isfinite(v) for v in values) and len(values) == 3 * len(rows)
print(f"{len(rows)} VSE_VELOCITY frames, all finite and available: {finite}; last Vx {rows[-1]['Vx']}")
sys.exit(0 if finite and len(rows) > 300 and abs(float(rows[-1]["Vx"]) - 20.0) < 0.5 else 1)
PYEOF
check "estimates kept coming, finite, Vx still near 20 m/s" test "$rc" -eq 0

echo "--- default kernel filters: foreign frames never reach the firmware"
"$FIRMWARE" --interface vcan0 2> "$WORK/filtered.txt" &
fw=$!
PIDS+=($fw)
sleep 0.5
cansend vcan0 123#1122334455667788
cansend vcan0 00000101#0011223344556677
cansend vcan0 101#R
sleep 0.3
stop "$fw"
cat "$WORK/filtered.txt"
check "nothing received" test "$(counter "$WORK/filtered.txt" received)" -eq 0
finish
