// Classifies, checks and decodes received frames, and latches the latest accepted sample of
// every input quantity with its time. One verdict per frame, so that every frame is counted
// once: accepted, or rejected under exactly one reason.
//
// Rate plausibility: a measurement the filter can gate (its NIS test), but an input it cannot:
// a corrupted steering angle that passes the frame's checks (many cars send it unprotected)
// would drive the model directly, and so would the ax that shares an unprotected frame with the
// yaw rate. So a quantity with a maximum rate (InputPlausibility) is rejected (kRate), and its
// frame with it, when it lies further from its last accepted value than that rate allows in the
// time since, or in one cycle of its message if that is longer (frames come in bursts). A value
// that really jumped (a sensor re-zeroed) is followed, not locked out: after kRateReanchor
// refusals in a row that each lie within the rate of the one before, the next such value is
// taken. Garbage does not line up like that, so a stream of it cannot take the latch over from
// the real frames between it. After kRateReferenceAge without an accepted value there is
// nothing to compare with.
//
// Flood detection: a frame of an unprotected message cannot say who sent it, but its rate of
// arrival can. Another sender on the id (a faulty node, an injection) raises it, which is how
// in-vehicle intrusion detectors find injected frames. Each right-length frame of such a message
// adds one cycle to a bucket that drains at 1.25 x real time; at kFloodCycles cycles ahead the
// message is flooded, and all its frames are refused (kFlood), real ones too since they cannot
// be told apart, until the bucket has drained to half. Its quantities then go stale, which the
// loop reports. The RAV4 log's real frames, bursts included, stay under 2.3 cycles ahead; a
// sender's stall of fewer than kFloodCycles cycles and the burst that catches up stay under the
// limit. Protected messages are not checked: their CRC and counter already refuse others' frames.
#pragma once

#include <cstdint>
#include <type_traits>

#include "vse/app/frame_counters.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/can/checksum.hpp"
#include "vse/can/codec.hpp"
#include "vse/can/e2e.hpp"
#include "vse/hal/can_frame.hpp"

namespace vse::app {

template <typename Scalar>
struct LatchedSample {         // the time first: 16 bytes in float
  std::int64_t time_ns = 0;    // when it was accepted
  Scalar value = 0;            // SI
  std::uint32_t sequence = 0;  // accepted frames so far (0: never received)
};

// Maximum rates of change, SI per second; 0: not checked. By default:
// - the handwheel angle, 2500 deg/s: beyond any driver (emergency steering reaches about
//   1000-1500 deg/s, the NHTSA J-turn's robot 1000) and any electric power steering;
// - the yaw rate, 20 rad/s^2: the tires bound a car's yaw acceleration by about
//   mu g m 2 lf lr / (L Iz), 8 rad/s^2 for a typical car at mu 1 (the RAV4 log's largest,
//   0.7). The gyro's noise (under 0.01 rad/s a sample) is far inside one cycle's 0.2 rad/s.
// ax and ay are not checked: a real accelerometer on a rough road steps by several m/s^2 from
// one frame to the next (ax 3.4 m/s^2 in 11 ms in the RAV4 log), so a limit that never refuses
// a real value would refuse little else. Nor is the speed: wheel speeds under ABS swing faster
// than the car; the speed frames of both protocols here are protected.
struct InputPlausibility {
  double max_rate[kQuantityCount] = {2500.0 * kDegToRad, 20.0, 0.0, 0.0, 0.0};
};
inline constexpr int kRateReanchor = 3;
inline constexpr std::int64_t kRateReferenceAge = 500'000'000;  // ns
inline constexpr std::int64_t kFloodCycles = 25;
static_assert(kFloodCycles * 65'535'000'000 / 1024 < INT32_MAX,
              "the bucket's level is kept in 32 bits of 1,024 ns ticks");

struct FrameVerdict {
  bool accepted = false;
  RejectReason reason = RejectReason::kCount;
  int message = -1;  // index in the InputProtocol, -1 if the frame is not one of its messages
  bool triggers_step = false;
};

// Scalar is the latch's: float decodes in float (can::decodeSingle) and latches float, for a
// filter that runs in float: the same verdicts, values within float's rounding of double's, and
// no conversion to double and back on an FPU that has no double.
template <typename Scalar>
class BasicInputDecoder {
 public:
  using Sample = LatchedSample<Scalar>;

  // The protocol is the application's and must outlive the decoder (kVseInputProtocol, or a
  // loaded profile's): it is referred to, not copied, so that it costs an ECU no RAM.
  explicit constexpr BasicInputDecoder(const InputProtocol& protocol,
                                       std::uint8_t e2e_max_delta = 3,
                                       const InputPlausibility& plausibility = {})
      : protocol_(&protocol), plausibility_(plausibility) {
    for (auto& r : receivers_) r = can::E2eReceiver(e2e_max_delta);
  }
  BasicInputDecoder(InputProtocol&&, std::uint8_t = 3, const InputPlausibility& = {}) = delete;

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

  const Sample& sample(Quantity q) const { return latch_[static_cast<int>(q)]; }
  // Time of the last accepted frame of message i (0 if none yet) and its sequence.
  std::int64_t lastAccepted(int i) const { return last_accepted_ns_[i]; }
  std::uint32_t acceptedCount(int i) const { return accepted_count_[i]; }
  const InputProtocol& protocol() const { return *protocol_; }
  // The E2E receiver status of message i's last protected frame (NOT_AVAILABLE before one).
  can::E2eStatus lastE2eStatus(int i) const { return last_e2e_[i]; }

 private:
  FrameVerdict classify(const hal::CanFrame& f, std::int64_t time_ns, FrameCounters& counters) {
    FrameVerdict v;
    if (f.error()) return reject(v, RejectReason::kErrorFrame);
    if (f.remote()) return reject(v, RejectReason::kRemote);
    for (int i = 0; i < protocol_->message_count; ++i) {
      const can::MessageDef& m = *protocol_->messages[i].message;
      if (m.id == f.id && m.extended == f.extended()) v.message = i;
    }
    if (v.message < 0) {
      return reject(v, f.extended() ? RejectReason::kExtended : RejectReason::kUnknownId);
    }
    const MessageBinding& b = protocol_->messages[v.message];
    const can::MessageDef& m = *b.message;
    if (f.len != m.dlc) return reject(v, RejectReason::kLength);
    const std::int64_t cycle_ns = cycleNs(m);
    if (m.protection == can::Protection::kNone && flooded(v.message, time_ns, cycle_ns)) {
      return reject(v, RejectReason::kFlood);
    }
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
    Scalar sums[kQuantityCount] = {};
    bool carries[kQuantityCount] = {};
    for (int s = 0; s < b.signal_count; ++s) {
      const can::SignalDef& def = m.signal(b.signals[s].signal);
      const auto d = decodeSignal(f.data, def);
      if (d.status == can::DecodeStatus::kNotAvailable) return reject(v, RejectReason::kInvalid);
      if (d.status == can::DecodeStatus::kOutOfRange) return reject(v, RejectReason::kRange);
      const int q = static_cast<int>(b.signals[s].quantity);
      sums[q] += static_cast<Scalar>(d.value) * static_cast<Scalar>(b.signals[s].to_si);
      carries[q] = true;
    }
    for (int q = 0; q < kQuantityCount; ++q) {
      if (carries[q] && !plausibleRate(q, static_cast<float>(sums[q]), time_ns, cycle_ns)) {
        return reject(v, RejectReason::kRate);
      }
    }
    for (int q = 0; q < kQuantityCount; ++q) {
      if (!carries[q]) continue;
      refused_[q].in_line = 0;
      Sample& l = latch_[q];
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

  static auto decodeSignal(const std::uint8_t* data, const can::SignalDef& s) {
    if constexpr (std::is_same_v<Scalar, float>) {
      return can::decodeSingle(data, s);
    } else {
      return can::decode(data, s);
    }
  }

  // Whether quantity q may take the value `to` at `time_ns` (the header's rate plausibility). A
  // refusal extends, or restarts, the line of refused values towards the re-anchoring. In float:
  // an ECU's FPU may have no double, and a limit needs no more than float's 7 digits. Inlined by
  // force, as E2eReceiver::check is: x86-64's GCC 12 left both out of line in the templated
  // classify (+212 instructions a loop iteration, docs/benchmarks.md). One call site each.
  [[gnu::always_inline]] bool plausibleRate(int q, float to, std::int64_t time_ns,
                                            std::int64_t cycle_ns) {
    const auto max_rate = static_cast<float>(plausibility_.max_rate[q]);
    const Sample& l = latch_[q];
    if (max_rate <= 0.0f || l.sequence == 0) return true;
    if (distance(time_ns, l.time_ns) > kRateReferenceAge) return true;
    if (withinRate(max_rate, cycle_ns, static_cast<float>(l.value), l.time_ns, to, time_ns)) {
      return true;
    }
    Refused& r = refused_[q];
    const bool in_line =
        r.in_line > 0 && withinRate(max_rate, cycle_ns, r.value, r.time_ns, to, time_ns);
    if (in_line && r.in_line >= kRateReanchor) return true;
    r.in_line = static_cast<std::uint8_t>(in_line ? r.in_line + 1 : 1);
    r.value = to;
    r.time_ns = time_ns;
    return false;
  }

  // Whether going from (from, from_ns) to (to, to_ns) keeps within max_rate, over at least one
  // cycle of the message. Times in ticks of 1,024 ns (a shift, not a 64-bit division).
  static bool withinRate(float max_rate, std::int64_t cycle_ns, float from, std::int64_t from_ns,
                         float to, std::int64_t to_ns) {
    std::int64_t span = distance(to_ns, from_ns);
    if (span < cycle_ns) span = cycle_ns;
    if (span > kMaxSpanNs) span = kMaxSpanNs;
    const float seconds = static_cast<float>(static_cast<std::int32_t>(span >> kTickShift)) * kTick;
    return (to > from ? to - from : from - to) <= max_rate * seconds;
  }
  static std::int64_t distance(std::int64_t a, std::int64_t b) { return a > b ? a - b : b - a; }
  static constexpr int kTickShift = 10;
  static constexpr float kTick = 1024e-9f;                           // s
  static constexpr std::int64_t kMaxSpanNs = std::int64_t{1} << 40;  // 18 min: fits the ticks

  // Adds a frame of message i at `time_ns` to its arrival bucket (the header's flood detection);
  // whether the message is flooded.
  bool flooded(int i, std::int64_t time_ns, std::int64_t cycle_ns) {
    Arrivals& a = arrivals_[i];
    const std::int64_t elapsed = time_ns > a.last_ns ? time_ns - a.last_ns : 0;
    if (time_ns > a.last_ns) a.last_ns = time_ns;
    const std::int64_t drained = (elapsed + elapsed / 4) >> kTickShift;
    const std::int64_t cycle = cycle_ns >> kTickShift;
    const std::int64_t limit = kFloodCycles * cycle;
    std::int64_t level = (a.level > drained ? a.level - drained : 0) + cycle;
    if (level >= limit) {
      level = limit;
      a.flooded = true;
    } else if (level <= limit / 2) {
      a.flooded = false;
    }
    a.level = static_cast<std::int32_t>(level);
    return a.flooded;
  }

  static FrameVerdict reject(FrameVerdict v, RejectReason r) {
    v.reason = r;
    return v;
  }

  const InputProtocol* protocol_;
  InputPlausibility plausibility_;
  // Per quantity, the last value refused for its rate and how many refusals in a row, each
  // within the rate of the one before, end with it.
  struct Refused {  // 16 bytes: the ECU's RAM is counted
    std::int64_t time_ns = 0;
    float value = 0.0f;
    std::uint8_t in_line = 0;
  };
  Refused refused_[kQuantityCount];
  // Per message, how far its frames have arrived ahead of its cycle (unprotected ones only).
  struct Arrivals {  // 16 bytes
    std::int64_t last_ns = 0;
    std::int32_t level = 0;  // ticks; at most kFloodCycles x 65,535 ms
    bool flooded = false;
  };
  Arrivals arrivals_[kMaxInputMessages];
  can::E2eReceiver receivers_[kMaxInputMessages];
  Sample latch_[kQuantityCount];
  std::int64_t last_accepted_ns_[kMaxInputMessages] = {};
  std::uint32_t accepted_count_[kMaxInputMessages] = {};
  can::E2eStatus last_e2e_[kMaxInputMessages] = {
      can::E2eStatus::kNotAvailable, can::E2eStatus::kNotAvailable, can::E2eStatus::kNotAvailable,
      can::E2eStatus::kNotAvailable};
};

// The decoder of the tools, the tests and a double firmware.
using InputDecoder = BasicInputDecoder<double>;

}  // namespace vse::app
