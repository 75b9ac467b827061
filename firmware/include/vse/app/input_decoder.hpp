// Classifies, checks and decodes received frames, and latches the latest accepted sample of
// every input quantity with its time. One verdict per frame, so that every frame is counted
// once: accepted, or rejected under exactly one reason.
//
// Rate plausibility: a measurement the filter can gate (its NIS test), but an input it cannot:
// a corrupted steering angle that passes the frame's checks (many cars send it unprotected)
// would drive the model directly. So a quantity with a maximum rate (InputPlausibility) is
// rejected (kRate) when it lies further from its last accepted value than that rate allows in
// the time since, or in one cycle of its message if that is longer (frames come in bursts). A
// value that really jumped (a sensor re-zeroed) is followed after kRateReanchor rejections in a
// row, not locked out; after kRateReferenceAge without an accepted value there is nothing to
// compare with.
#pragma once

#include <cstdint>

#include "vse/app/frame_counters.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/can/checksum.hpp"
#include "vse/can/codec.hpp"
#include "vse/can/e2e.hpp"
#include "vse/hal/can_frame.hpp"

namespace vse::app {

struct LatchedSample {
  double value = 0.0;          // SI
  std::int64_t time_ns = 0;    // when it was accepted
  std::uint32_t sequence = 0;  // accepted frames so far (0: never received)
};

// Maximum rates of change, SI per second; 0: not checked. By default only the handwheel angle's:
// 2500 deg/s, beyond any driver (emergency steering reaches about 1000-1500 deg/s, the NHTSA
// J-turn's robot 1000) and any electric power steering. ax is not checked: a real accelerometer
// on a rough road steps by several m/s^2 from one frame to the next (3.4 m/s^2 in 11 ms in
// the RAV4 log), so a limit that never refuses a real value would refuse little else.
struct InputPlausibility {
  double max_rate[kQuantityCount] = {2500.0 * kDegToRad, 0.0, 0.0, 0.0, 0.0};
};
inline constexpr int kRateReanchor = 3;
inline constexpr std::int64_t kRateReferenceAge = 500'000'000;  // ns

struct FrameVerdict {
  bool accepted = false;
  RejectReason reason = RejectReason::kCount;
  int message = -1;  // index in the InputProtocol, -1 if the frame is not one of its messages
  bool triggers_step = false;
};

class InputDecoder {
 public:
  explicit constexpr InputDecoder(const InputProtocol& protocol, std::uint8_t e2e_max_delta = 3,
                                  const InputPlausibility& plausibility = {})
      : protocol_(protocol), plausibility_(plausibility) {
    for (auto& r : receivers_) r = can::E2eReceiver(e2e_max_delta);
  }

  // Checks one frame; on acceptance latches its signals at `time_ns`. Updates the counters.
  FrameVerdict process(const hal::CanFrame& f, std::int64_t time_ns, FrameCounters& counters) {
    ++counters.received;
    FrameVerdict v = classify(f, time_ns, counters);
    if (v.accepted) {
      ++counters.accepted;
    } else {
      ++counters.rejected[static_cast<int>(v.reason)];
    }
    return v;
  }

  const LatchedSample& sample(Quantity q) const { return latch_[static_cast<int>(q)]; }
  // Time of the last accepted frame of message i (0 if none yet) and its sequence.
  std::int64_t lastAccepted(int i) const { return last_accepted_ns_[i]; }
  std::uint32_t acceptedCount(int i) const { return accepted_count_[i]; }
  const InputProtocol& protocol() const { return protocol_; }
  // The E2E receiver status of message i's last protected frame (NOT_AVAILABLE before one).
  can::E2eStatus lastE2eStatus(int i) const { return last_e2e_[i]; }

 private:
  FrameVerdict classify(const hal::CanFrame& f, std::int64_t time_ns, FrameCounters& counters) {
    FrameVerdict v;
    if (f.error()) return reject(v, RejectReason::kErrorFrame);
    if (f.remote()) return reject(v, RejectReason::kRemote);
    for (int i = 0; i < protocol_.message_count; ++i) {
      const can::MessageDef& m = *protocol_.messages[i].message;
      if (m.id == f.id && m.extended == f.extended()) v.message = i;
    }
    if (v.message < 0) {
      return reject(v, f.extended() ? RejectReason::kExtended : RejectReason::kUnknownId);
    }
    const MessageBinding& b = protocol_.messages[v.message];
    const can::MessageDef& m = *b.message;
    if (f.len != m.dlc) return reject(v, RejectReason::kLength);
    if (m.protection == can::Protection::kToyotaChecksum &&
        !can::toyotaChecksumOk(f.id, f.data, f.len)) {
      return reject(v, RejectReason::kCrc);
    }
    if (m.protection == can::Protection::kE2eP11) {
      const auto e2e = receivers_[v.message].check(m.data_id, f.data, f.len, m.dlc);
      last_e2e_[v.message] = e2e.status;
      switch (e2e.status) {
        case can::E2eStatus::kOk:
          break;
        case can::E2eStatus::kOkSomeLost:
          counters.lost += e2e.lost;
          break;
        case can::E2eStatus::kRepeated:
          return reject(v, RejectReason::kRepeated);
        case can::E2eStatus::kWrongSequence:
          return reject(v, RejectReason::kSequence);
        default:
          return reject(v, RejectReason::kCrc);
      }
    }
    // Sum each quantity's terms; latch nothing unless every signal of the frame decodes.
    double sums[kQuantityCount] = {};
    bool carries[kQuantityCount] = {};
    for (int s = 0; s < b.signal_count; ++s) {
      const can::Decoded d = can::decode(f.data, m.signal(b.signals[s].signal));
      if (d.status == can::DecodeStatus::kNotAvailable) return reject(v, RejectReason::kInvalid);
      if (d.status == can::DecodeStatus::kOutOfRange) return reject(v, RejectReason::kRange);
      const int q = static_cast<int>(b.signals[s].quantity);
      sums[q] += d.value * b.signals[s].to_si;
      carries[q] = true;
    }
    for (int q = 0; q < kQuantityCount; ++q) {
      if (carries[q] && !plausibleRate(q, sums[q], time_ns, m.cycle_ms)) {
        return reject(v, RejectReason::kRate);
      }
    }
    for (int q = 0; q < kQuantityCount; ++q) {
      if (!carries[q]) continue;
      rate_rejections_[q] = 0;
      LatchedSample& l = latch_[q];
      l.value = sums[q];
      l.time_ns = time_ns;
      ++l.sequence;
    }
    last_accepted_ns_[v.message] = time_ns;
    ++accepted_count_[v.message];
    v.accepted = true;
    v.triggers_step = b.triggers_step;
    return v;
  }

  // Whether quantity q may take `value` at `time_ns` (the header's rate plausibility). Counts a
  // refusal towards the re-anchoring.
  bool plausibleRate(int q, double value, std::int64_t time_ns, std::uint16_t cycle_ms) {
    const double max_rate = plausibility_.max_rate[q];
    const LatchedSample& l = latch_[q];
    if (max_rate <= 0.0 || l.sequence == 0) return true;
    const std::int64_t age = time_ns > l.time_ns ? time_ns - l.time_ns : l.time_ns - time_ns;
    if (age > kRateReferenceAge || rate_rejections_[q] >= kRateReanchor) return true;
    const std::int64_t cycle = static_cast<std::int64_t>(cycle_ms > 0 ? cycle_ms : 10) * 1'000'000;
    const double seconds = static_cast<double>(age > cycle ? age : cycle) * 1e-9;
    const double change = value > l.value ? value - l.value : l.value - value;
    if (change <= max_rate * seconds) return true;
    ++rate_rejections_[q];
    return false;
  }

  static FrameVerdict reject(FrameVerdict v, RejectReason r) {
    v.reason = r;
    return v;
  }

  InputProtocol protocol_;
  InputPlausibility plausibility_;
  std::uint8_t rate_rejections_[kQuantityCount] = {};  // in a row, per quantity
  can::E2eReceiver receivers_[kMaxInputMessages];
  LatchedSample latch_[kQuantityCount];
  std::int64_t last_accepted_ns_[kMaxInputMessages] = {};
  std::uint32_t accepted_count_[kMaxInputMessages] = {};
  can::E2eStatus last_e2e_[kMaxInputMessages] = {
      can::E2eStatus::kNotAvailable, can::E2eStatus::kNotAvailable, can::E2eStatus::kNotAvailable,
      can::E2eStatus::kNotAvailable};
};

}  // namespace vse::app
