// Every received frame is accounted for: received = accepted + the sum of rejected[reason].
// These counters go on the bus (VSE_DIAG) and are printed when the firmware ends.
#pragma once

#include <cstdint>

namespace vse::app {

enum class RejectReason : std::uint8_t {
  kCrc,         // E2E ERROR (CRC mismatch or counter 15), or a vendor checksum mismatch
  kLength,      // DLC differs from the DBC's
  kRepeated,    // E2E REPEATED: same counter as the last accepted frame
  kSequence,    // E2E WRONG_SEQUENCE: counter jumped too far
  kInvalid,     // a signal carries its "not available" value (the bus's NaN)
  kRange,       // a signal outside its DBC range
  kRate,        // an input moved further since its last accepted value than it physically can
  kFlood,       // an unprotected message arriving faster than its cycle: another sender on its id
  kUnknownId,   // a standard id the firmware does not use
  kExtended,    // an extended-id frame (the protocol has none)
  kRemote,      // a remote-request frame
  kErrorFrame,  // an error frame from the controller
  kCount
};

inline constexpr const char* kRejectReasonNames[] = {
    "crc",  "length", "repeated",   "sequence", "invalid", "range",
    "rate", "flood",  "unknown_id", "extended", "remote",  "error_frame"};
static_assert(sizeof(kRejectReasonNames) / sizeof(kRejectReasonNames[0]) ==
              static_cast<int>(RejectReason::kCount));

struct FrameCounters {
  std::uint32_t received = 0;
  std::uint32_t accepted = 0;
  std::uint32_t rejected[static_cast<int>(RejectReason::kCount)] = {};
  std::uint32_t lost = 0;          // frames E2E says were lost (counter gaps in accepted frames)
  std::uint32_t stale_events = 0;  // a message went from fresh to stale
  std::uint32_t steps = 0;
  std::uint32_t missed_deadlines = 0;  // cycles that ended after the next deadline
  std::uint32_t skipped_cycles = 0;    // deadlines passed over to resynchronise
  // The IMU-or-timeout mode's steps taken without the IMU, and IMU frames that came after their
  // cycle's timeout step (latched, not stepped).
  std::uint32_t timeout_steps = 0;
  std::uint32_t late_triggers = 0;
  std::uint32_t sent = 0;
  std::uint32_t send_dropped = 0;

  std::uint32_t rejectedTotal() const {
    std::uint32_t n = 0;
    for (std::uint32_t r : rejected) n += r;
    return n;
  }
  std::uint32_t rejectedFor(RejectReason r) const { return rejected[static_cast<int>(r)]; }
  bool balanced() const { return received == accepted + rejectedTotal(); }
};

}  // namespace vse::app
