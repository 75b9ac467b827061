// Builds the firmware's output frames (VSE_VELOCITY, VSE_YAW_FORCE, VSE_SIGMA, VSE_STATUS,
// VSE_DIAG, VSE_OFFSETS) from one step's estimate, with E2E protection. A value outside its
// signal's range is sent clamped and flagged in the status frame (validity bit 6), never wrapped.
#pragma once

#include <cstdint>

#include "vse/app/frame_counters.hpp"
#include "vse/app/sensor_offsets.hpp"
#include "vse/can/e2e.hpp"
#include "vse/can/static_encode.hpp"
#include "vse/hal/can_bus.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::app {

// Validity bits of VSE_STATUS (the DBC's comment documents the same).
enum Validity : std::uint8_t {
  kValidEstimate = 1u << 0,
  kValidSteeringFresh = 1u << 1,
  kValidImuFresh = 1u << 2,
  kValidSpeedFresh = 1u << 3,
  kValidInputHeld = 1u << 4,
  kValidBusOk = 1u << 5,
  kValidOutputClamped = 1u << 6,
};

enum class UpdateMode : std::uint8_t { kFull = 0, kPartial = 1, kPredictOnly = 2, kNotStepped = 3 };

// One step's estimate as it goes out, in the loop's scalar T: a float build encodes its float
// estimate directly (on a single-precision FPU a conversion to double is a software call).
template <typename T>
struct BasicEstimateSnapshot {
  T vx = 0, vy = 0, yaw_rate = 0, fxf = 0, fxr = 0, sideslip = 0;  // SI
  T sd_vx = 0, sd_vy = 0, sd_yaw_rate = 0, sd_fxf = 0, sd_fxr = 0, sd_sideslip = 0;
  std::uint8_t technique = 0;
  std::uint8_t validity = 0;
  UpdateMode mode = UpdateMode::kNotStepped;
  std::uint8_t nis_dof = 0;
  std::uint32_t faults = 0;
  T nis = 0;
  std::uint32_t reset_count = 0;
  T yaw_rate_offset = 0, lateral_accel_offset = 0;  // subtracted from the sensors, SI
  OffsetState offset_state = OffsetState::kInitial;
  std::uint32_t offset_samples = 0;
};

inline constexpr int kOutputFrames = 6;
inline constexpr int kDiagPages = 12;

class OutputEncoder {
 public:
  // Fills out[0..kOutputFrames) and returns the validity byte that went out.
  template <typename T>
  std::uint8_t encode(const BasicEstimateSnapshot<T>& e, const FrameCounters& c,
                      const hal::BusStatus& bus, hal::CanFrame (&out)[kOutputFrames]) {
    namespace p = vse::protocol;
    std::uint8_t flags = 0;
    {
      namespace s = p::vse_velocity;
      can::PayloadWord w;
      flags |= w.put<p::kVseVelocity, s::kVx>(e.vx);
      flags |= w.put<p::kVseVelocity, s::kVy>(e.vy);
      flags |= w.put<p::kVseVelocity, s::kSideslip>(e.sideslip);
      finish(out[0], p::kVseVelocity, w);
    }
    {
      namespace s = p::vse_yaw_force;
      can::PayloadWord w;
      flags |= w.put<p::kVseYawForce, s::kYawRate>(e.yaw_rate);
      flags |= w.put<p::kVseYawForce, s::kFrontForce>(e.fxf);
      flags |= w.put<p::kVseYawForce, s::kRearForce>(e.fxr);
      finish(out[1], p::kVseYawForce, w);
    }
    {
      namespace s = p::vse_sigma;
      can::PayloadWord w;
      flags |= w.put<p::kVseSigma, s::kSideslipSigma>(e.sd_sideslip);
      flags |= w.put<p::kVseSigma, s::kYawRateSigma>(e.sd_yaw_rate);
      flags |= w.put<p::kVseSigma, s::kVxSigma>(e.sd_vx);
      flags |= w.put<p::kVseSigma, s::kVySigma>(e.sd_vy);
      flags |= w.put<p::kVseSigma, s::kFrontForceSigma>(e.sd_fxf);
      flags |= w.put<p::kVseSigma, s::kRearForceSigma>(e.sd_fxr);
      finish(out[2], p::kVseSigma, w);
    }

    std::uint8_t validity = e.validity;
    if (flags != 0) validity |= kValidOutputClamped;
    if (bus.state == hal::BusState::kUp) validity |= kValidBusOk;
    {
      namespace s = p::vse_status;
      can::PayloadWord w;
      w.put<p::kVseStatus, s::kTechnique>(e.technique);
      w.put<p::kVseStatus, s::kValidity>(validity);
      w.put<p::kVseStatus, s::kUpdateMode>(static_cast<std::uint8_t>(e.mode));
      w.put<p::kVseStatus, s::kNisDof>(e.nis_dof);
      w.put<p::kVseStatus, s::kFaults>(e.faults & 0xFFFFu);
      w.put<p::kVseStatus, s::kNis>(e.nis);  // saturates at 25.5
      w.put<p::kVseStatus, s::kResetCount>(e.reset_count % 256u);
      w.put<p::kVseStatus, s::kOffsetState>(static_cast<std::uint8_t>(e.offset_state));
      finish(out[3], p::kVseStatus, w);
    }

    encodeDiag(out[4], c, bus);

    {
      namespace s = p::vse_offsets;
      can::PayloadWord w;
      w.put<p::kVseOffsets, s::kYawRateOffset>(e.yaw_rate_offset);
      w.put<p::kVseOffsets, s::kLateralAccelOffset>(e.lateral_accel_offset);
      w.put<p::kVseOffsets, s::kOffsetSamples>(e.offset_samples);
      finish(out[5], p::kVseOffsets, w);
    }
    for (int i = 0; i < kOutputFrames; ++i) senders_[i].protect(kDefs[i]->data_id, out[i].data, 8);
    return validity;
  }

 private:
  static constexpr const can::MessageDef* kDefs[kOutputFrames] = {
      &protocol::kVseVelocity, &protocol::kVseYawForce, &protocol::kVseSigma,
      &protocol::kVseStatus,   &protocol::kVseDiag,     &protocol::kVseOffsets};

  static void finish(hal::CanFrame& f, const can::MessageDef& m, const can::PayloadWord& w) {
    f = hal::CanFrame{};
    f.id = m.id;
    f.len = m.dlc;
    w.store(f.data);
  }

  // One page of the multiplexed diagnostic frame: its number and one or two counters, which go
  // out modulo 2^24 (the DBC says so).
  template <std::uint8_t A>
  static void putPage(can::PayloadWord& w, std::uint8_t page, std::uint32_t a) {
    namespace d = vse::protocol::vse_diag;
    w.put<protocol::kVseDiag, d::kPage>(page);
    w.put<protocol::kVseDiag, A>(a % (1u << 24));
  }
  template <std::uint8_t A, std::uint8_t B>
  static void putPage(can::PayloadWord& w, std::uint8_t page, std::uint32_t a, std::uint32_t b) {
    putPage<A>(w, page, a);
    w.put<protocol::kVseDiag, B>(b % (1u << 24));
  }

  void encodeDiag(hal::CanFrame& f, const FrameCounters& c, const hal::BusStatus& bus) {
    namespace d = vse::protocol::vse_diag;
    auto r = [&](RejectReason reason) { return c.rejectedFor(reason); };
    can::PayloadWord w;
    switch (page_) {
      case 0:
        putPage<d::kRxFrames, d::kRxAccepted>(w, page_, c.received, c.accepted);
        break;
      case 1:
        putPage<d::kRejectedCrc, d::kRejectedLength>(w, page_, r(RejectReason::kCrc),
                                                     r(RejectReason::kLength));
        break;
      case 2:
        putPage<d::kRejectedRepeated, d::kRejectedSequence>(w, page_, r(RejectReason::kRepeated),
                                                            r(RejectReason::kSequence));
        break;
      case 3:
        putPage<d::kRejectedInvalid, d::kRejectedRange>(w, page_, r(RejectReason::kInvalid),
                                                        r(RejectReason::kRange));
        break;
      case 4:
        putPage<d::kRejectedUnknownId, d::kRejectedExtended>(w, page_, r(RejectReason::kUnknownId),
                                                             r(RejectReason::kExtended));
        break;
      case 5:
        putPage<d::kRejectedRemote, d::kRejectedErrorFrame>(w, page_, r(RejectReason::kRemote),
                                                            r(RejectReason::kErrorFrame));
        break;
      case 6:
        putPage<d::kLostFrames, d::kStaleEvents>(w, page_, c.lost, c.stale_events);
        break;
      case 7:
        putPage<d::kMissedDeadlines, d::kSkippedCycles>(w, page_, c.missed_deadlines,
                                                        c.skipped_cycles);
        break;
      case 8:
        putPage<d::kTxDropped, d::kRxOverflow>(w, page_, c.send_dropped, bus.rx_overflow);
        break;
      case 9:
        putPage<d::kBusErrors, d::kBusReopens>(w, page_, bus.bus_errors, bus.reopens);
        break;
      case 10:
        putPage<d::kRejectedRate, d::kRejectedFlood>(w, page_, r(RejectReason::kRate),
                                                     r(RejectReason::kFlood));
        break;
      default:
        putPage<d::kTimeoutSteps, d::kLateTriggers>(w, page_, c.timeout_steps, c.late_triggers);
        break;
    }
    finish(f, protocol::kVseDiag, w);
    page_ = static_cast<std::uint8_t>((page_ + 1) % kDiagPages);
  }

  can::E2eSender senders_[kOutputFrames];
  std::uint8_t page_ = 0;
};

}  // namespace vse::app
