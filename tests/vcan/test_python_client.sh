#!/usr/bin/env bash
# Issue 4 point 3: a third-party client (python3-can and an independent Python codec of the
# DBC) sends sensor frames for a steady turn and reads vse-firmware's estimates back. The
# firmware runs in its default periodic mode, with --rt (SCHED_FIFO, mlockall) as on a car,
# and ends on SIGTERM with its counters.
BUILD=$1
source "$(dirname "$0")/common.sh"

"$FIRMWARE" --interface vcan0 --rt 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 0.5
rc=0
$CLIENT client --duration 3 || rc=$?
check "the client's checks" test "$rc" -eq 0
check "the firmware is still running" kill -0 "$fw"
stop "$fw" TERM
cat "$WORK/firmware.txt"
check "SIGTERM ended it cleanly with its counters" grep -q "^received=" "$WORK/firmware.txt"
check "every received frame accounted for" grep -q 'balanced=yes' "$WORK/firmware.txt"
check "no frame rejected" test "$(counter "$WORK/firmware.txt" rejected)" -eq 0
finish
