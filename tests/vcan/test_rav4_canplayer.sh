#!/usr/bin/env bash
# Issue 7 point 2 on a bus: canplayer plays the RAV4's whole 60 s log onto vcan0 in real time
# while vse-firmware runs on it with the RAV4 profile, receiving every id (--all-ids), and
# candump records the estimates. Every frame is accounted for (received or counted as a kernel
# overflow), the accepted and rejected counts equal the offline replay's (but for the flood
# verdicts, below), the estimates on the bus are finite (one per step), the offset is learned.
BUILD=$1
source "$(dirname "$0")/common.sh"
PROFILE="$ROOT/firmware/profiles/toyota-rav4/rav4.profile"
LOG="$ROOT/tests/data/rav4/bus0.candump.log"

"$FIRMWARE" --profile "$PROFILE" --replay "$LOG" --output /dev/null 2> "$WORK/offline.txt"
# candump's queue and drain as in test_replay_equivalence.sh: every estimate frame is counted.
start_recorder "$WORK/live.log" 200:7F0
"$FIRMWARE" --interface vcan0 --profile "$PROFILE" --all-ids 2> "$WORK/firmware.txt" &
fw=$!
PIDS+=($fw)
sleep 1
canplayer -I "$LOG" vcan0=can0
sleep 1
stop "$fw"
sleep 2
kill -INT "${PIDS[0]}" 2>/dev/null || true
cat "$WORK/firmware.txt"

frames=$(wc -l < "$LOG")
received=$(counter "$WORK/firmware.txt" received)
overflow=$(counter "$WORK/firmware.txt" rx_overflow)
echo "log frames $frames, received $received, kernel overflow $overflow"
check "every frame of the log accounted for" test "$((received + overflow))" -eq "$frames"
check "received = accepted + rejected by reason" grep -q 'balanced=yes' "$WORK/firmware.txt"
if [ "$overflow" -eq 0 ]; then
  for c in rejected_length rejected_unknown_id rejected_crc; do
    check "$c as in the offline replay" \
      test "$(counter "$WORK/firmware.txt" $c)" -eq "$(counter "$WORK/offline.txt" $c)"
  done
  # The one verdict that depends on when frames arrive: after a stall of the user-mode kernel
  # canplayer sends the overdue frames in a burst, which the flood detection cannot tell from an
  # injection (input_decoder.hpp) and refuses. Every frame the offline replay accepted is
  # accepted here, or refused as a flood.
  live_flood=$(counter "$WORK/firmware.txt" rejected_flood)
  echo "refused as a flood: live $live_flood, offline $(counter "$WORK/offline.txt" rejected_flood)"
  check "accepted, or refused as a flood, as in the offline replay" \
    test "$(( $(counter "$WORK/firmware.txt" accepted) + live_flood ))" -eq \
    "$(( $(counter "$WORK/offline.txt" accepted) + $(counter "$WORK/offline.txt" rejected_flood) ))"
fi
check "the yaw-rate offset was learned" test "$(counter "$WORK/firmware.txt" offset_state)" -eq 2
check "no estimator reset" test "$(counter "$WORK/firmware.txt" resets)" -eq 0

$DECODE "$WORK/live.log" --message VSE_VELOCITY > "$WORK/velocity.csv"
# Every cycle's estimate frame is on the bus (the firmware sends six frames a cycle) and finite.
# How many cycles ran depends on how much CPU the user-mode kernel got (a starved loop skips
# cycles and counts them, skipped_cycles), so the bus is compared with the firmware's own count,
# not with a fixed number; 1,000 steps (10 s of the log) is the least that says the run happened.
sent=$(counter "$WORK/firmware.txt" sent)
steps=$(counter "$WORK/firmware.txt" steps)
rc=0
$PY - "$WORK/velocity.csv" "$sent" "$steps" <<'PYEOF' || rc=$?
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cycles, steps = int(sys.argv[2]) // 6, int(sys.argv[3])
bad = [r for r in rows if any(v == "" or not math.isfinite(float(v)) for v in r.values())]
print(f"{len(rows)} VSE_VELOCITY frames on the bus for {cycles} cycles ({steps} steps), "
      f"{len(bad)} with a value not available")
sys.exit(0 if len(rows) == cycles and steps >= 1000 and not bad else 1)
PYEOF
check "estimates on the bus finite throughout" test "$rc" -eq 0
finish
