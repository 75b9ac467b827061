// A real car on bare metal: 60 s of a Toyota RAV4's powertrain bus (tests/data/rav4; the frames
// of the profile's three input messages, as the controller's acceptance filter would pass them,
// in flash) through the firmware loop configured by the car's compiled profile
// (firmware/profiles/toyota-rav4/rav4_profile.hpp, which vse-profile2cpp makes from rav4.profile):
// the car's own DBC layout with Motorola signals, Toyota checksums, its 12 and 24 ms cycles, its
// vehicle, and the offsets learned on the drive. A real drive has no truth: the run prints the
// fusion's consistency (mean NIS, gated steps), the RMS of the sideslip and yaw rate the loop
// published, a digest of the estimate frames it sent (demo_support.hpp), and the figures every
// demonstration prints.
//
// Built for the MPS2 boards and for the host like demo.cpp; the host's output is
// car_reference.txt (docs/targets.md, "A car's profile on bare metal").
#include <cmath>
#include <cstdint>

#include "board.hpp"
#include "car_recording.hpp"
#include "demo_support.hpp"
#include "toyota-rav4/rav4_profile.hpp"
#include "vse/app/firmware_loop.hpp"
#include "vse/app/profile_settings.hpp"
#include "vse/can/codec.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/hal/can_controller.hpp"
#include "vse/hal/memory_bus.hpp"
#include "vse/protocol/vse_protocol.hpp"

#ifndef VSE_DEMO_SCALAR
#define VSE_DEMO_SCALAR double
#endif

namespace {

namespace p = vse::protocol;
namespace rav4 = vse::profiles::toyota_rav4;
using vse::demo::Line;
constexpr auto kTechnique = vse::estimator::kAllTechniques[2];  // MLP-RAEKF, the default

// A receiver on the bus: what the loop published, decoded as a receiver would.
class PublishedEstimates {
 public:
  void receive(const vse::hal::CanFrame& f) {
    digest_.add(f);
    if (f.id == p::kVseVelocity.id) {
      const double beta =
          vse::can::decode(f.data, p::kVseVelocity.signal(p::vse_velocity::kSideslip)).value;
      beta_sq_ += beta * beta;
    }
    if (f.id == p::kVseYawForce.id) {
      const double r =
          vse::can::decode(f.data, p::kVseYawForce.signal(p::vse_yaw_force::kYawRate)).value;
      r_sq_ += r * r;
      ++steps_;
    }
  }
  double sideslipRms() const { return steps_ > 0 ? std::sqrt(beta_sq_ / steps_) : 0.0; }
  double yawRateRms() const { return steps_ > 0 ? std::sqrt(r_sq_ / steps_) : 0.0; }
  std::uint32_t digest() const { return digest_.value(); }

 private:
  vse::demo::EstimateFrameDigest digest_;
  std::uint32_t steps_ = 0;
  double beta_sq_ = 0.0, r_sq_ = 0.0;
};
using Controller = vse::demo::RecordedController<PublishedEstimates>;
constexpr std::uint32_t kFrames =
    sizeof(vse::demo::kRecordedFrames) / sizeof(vse::demo::kRecordedFrames[0]);
constexpr int kImu = rav4::kInputProtocol.messageOf(vse::app::Quantity::kYawRate);

// As vse-firmware --profile rav4.profile --step-on imu configures itself.
vse::app::LoopConfig loopConfig() {
  vse::app::LoopConfig c;
  c.trigger = vse::app::StepTrigger::kImuFrame;
  vse::app::applyProfile(rav4::kSettings, c);
  return c;
}

vse::estimator::FilterConfig filterConfig() {
  vse::estimator::FilterConfig c = vse::estimator::defaultConfig();
  vse::app::applyProfile(rav4::kSettings, c);
  c.dt = rav4::kInputProtocol.triggerCycleMs() * 1e-3;
  return c;
}

template <typename Scalar>
bool runCarDemo() {
  using Filter = vse::demo::TimedFilter<
      vse::estimator::FilterFor<kTechnique.filter, kTechnique.adapt, Scalar>>;
  using Bus = vse::hal::ControllerBus<Controller>;
  using Loop = vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, Filter>;
  static PublishedEstimates published;
  static Controller controller(vse::demo::kRecordedFrames, kFrames,
                               rav4::kInputProtocol.messages[kImu].message->id, published);
  static Bus bus(controller);
  static vse::hal::ManualClock clock{0};
  static Loop loop(bus, clock, loopConfig(), filterConfig(), kTechnique, rav4::kInputProtocol);

  const std::uint32_t nop_ticks = vse::demo::calibrateTimer();
  const std::uint64_t loop_ticks = vse::demo::playRecording(controller, loop);

  const vse::app::FrameCounters& c = loop.counters();
  const vse::app::FusionStatistics& s = loop.statistics();
  Line line;
  vse::demo::printRunHeader(line, kTechnique.name().data(), sizeof(Scalar) == 4);
  line.s("profile: ").s(rav4::kName.data()).print();
  line.s("steps=")
      .u(c.steps)
      .s(" nis_mean=")
      .f(s.meanNis(), 6)
      .s(" gated_steps=")
      .u(s.gated_steps)
      .s(" beta_rms_rad=")
      .f(published.sideslipRms(), 9)
      .s(" r_rms_rad_s=")
      .f(published.yawRateRms(), 9)
      .print();
  line.s("frames_digest=").u(published.digest()).print();
  vse::demo::printRunFigures(line, c, nop_ticks, loop_ticks);
  // Every frame is one of the profile's (the recording is what its acceptance filter passes).
  return c.steps > 0 && c.balanced() && c.received == kFrames &&
         c.rejectedFor(vse::app::RejectReason::kUnknownId) == 0 && vse::board::heapCalls() == 0;
}

}  // namespace

int main() {
  vse::board::init();
#if defined(VSE_DEMO_ALL)
  const bool ok = runCarDemo<double>() && runCarDemo<float>();
#else
  const bool ok = runCarDemo<VSE_DEMO_SCALAR>();
#endif
  Line().s(ok ? "demo: ok" : "demo: FAILED").print();
  return ok ? 0 : 1;
}
