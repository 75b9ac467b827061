// The bare-metal demonstration: a recorded double lane change (tests/data/dlc_8s.candump, in
// flash) goes through the firmware loop exactly as on a car: a CAN controller (here one that
// plays the recording) -> ControllerBus -> FirmwareLoop (decode, E2E, step, encode, send). What
// the loop sends is decoded as a receiver on the bus would, and compared with the simulation's
// truth. It prints the RMSE, a digest of the estimate frames, the loop's counters, the heap calls
// (none), the stack used and, with a timer, the instructions per estimator step and per loop
// iteration.
//
// Built for the MPS2 boards (board_mps2.cpp) and for the host (board_host.cpp): the host's
// printed figures are the reference the target's are compared with (docs/targets.md).
#include <cmath>
#include <cstdint>

#include "board.hpp"
#include "demo_support.hpp"
#include "recording.hpp"
#include "vse/app/firmware_loop.hpp"
#include "vse/can/codec.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/hal/can_controller.hpp"
#include "vse/hal/memory_bus.hpp"
#include "vse/protocol/vse_protocol.hpp"

// A target build runs one technique and scalar (VSE_DEMO_TECHNIQUE 0..5, VSE_DEMO_SCALAR); the
// host build (VSE_DEMO_ALL) runs all twelve, one after the other: its output is the reference.
#ifndef VSE_DEMO_TECHNIQUE
#define VSE_DEMO_TECHNIQUE 2  // MLP-RAEKF
#endif
#ifndef VSE_DEMO_SCALAR
#define VSE_DEMO_SCALAR double
#endif

namespace {

namespace p = vse::protocol;
constexpr int kSteps = sizeof(vse::demo::kTruthSideslip) / sizeof(vse::demo::kTruthSideslip[0]);

using vse::demo::Line;

// A receiver on the bus: decodes what the loop sends as a receiver would and compares it with
// the simulation's truth at each step; and digests the estimate frames.
class TruthComparison {
 public:
  void receive(const vse::hal::CanFrame& f) {
    digest_.add(f);
    if (f.id == p::kVseVelocity.id && step_ < kSteps) {
      const double beta =
          vse::can::decode(f.data, p::kVseVelocity.signal(p::vse_velocity::kSideslip)).value;
      const double e = beta - static_cast<double>(vse::demo::kTruthSideslip[step_]);
      beta_sq_ += e * e;
    }
    if (f.id == p::kVseYawForce.id && step_ < kSteps) {
      const double r =
          vse::can::decode(f.data, p::kVseYawForce.signal(p::vse_yaw_force::kYawRate)).value;
      const double e = r - static_cast<double>(vse::demo::kTruthYawRate[step_]);
      r_sq_ += e * e;
      ++step_;
    }
  }
  double betaRmse() const { return std::sqrt(beta_sq_ / step_); }
  double yawRateRmse() const { return std::sqrt(r_sq_ / step_); }
  std::uint32_t digest() const { return digest_.value(); }

 private:
  vse::demo::EstimateFrameDigest digest_;
  int step_ = 0;
  double beta_sq_ = 0.0, r_sq_ = 0.0;
};
using Controller = vse::demo::RecordedController<TruthComparison>;
constexpr std::uint32_t kFrames =
    sizeof(vse::demo::kRecordedFrames) / sizeof(vse::demo::kRecordedFrames[0]);

vse::app::LoopConfig loopConfig() {
  vse::app::LoopConfig c;
  c.trigger = vse::app::StepTrigger::kImuFrame;
  return c;
}

vse::estimator::FilterConfig filterConfig() {
  vse::estimator::FilterConfig c = vse::estimator::defaultConfig();
  c.dt = vse::app::vseInputProtocol().triggerCycleMs() * 1e-3;  // as vse-firmware --step-on imu
  return c;
}

template <vse::estimator::Technique kTechnique, typename Scalar>
bool runDemo() {
  using Filter = vse::demo::TimedFilter<
      vse::estimator::FilterFor<kTechnique.filter, kTechnique.adapt, Scalar>>;
  using Bus = vse::hal::ControllerBus<Controller>;
  using Loop = vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, Filter>;
  // Static: sized at compile time, in .bss, not on the stack.
  static TruthComparison truth;
  static Controller controller(vse::demo::kRecordedFrames, kFrames, p::kVseImu.id, truth);
  static Bus bus(controller);
  static vse::hal::ManualClock clock{0};
  static Loop loop(bus, clock, loopConfig(), filterConfig(), kTechnique);

  const std::uint32_t nop_ticks = vse::demo::calibrateTimer();
  const std::uint64_t loop_ticks = vse::demo::playRecording(controller, loop);

  const vse::app::FrameCounters& c = loop.counters();
  Line line;
  vse::demo::printRunHeader(line, kTechnique.name().data(), sizeof(Scalar) == 4);
  line.s("steps=")
      .u(c.steps)
      .s(" beta_rmse_rad=")
      .f(truth.betaRmse(), 9)
      .s(" r_rmse_rad_s=")
      .f(truth.yawRateRmse(), 9)
      .print();
  line.s("frames_digest=").u(truth.digest()).print();
  vse::demo::printRunFigures(line, c, nop_ticks, loop_ticks);
  return c.steps == static_cast<std::uint32_t>(kSteps) && c.balanced() && c.rejectedTotal() == 0 &&
         vse::board::heapCalls() == 0;
}

}  // namespace

int main() {
  vse::board::init();
  using vse::estimator::kAllTechniques;
#if defined(VSE_DEMO_ALL)
  const bool ok = runDemo<kAllTechniques[0], double>() && runDemo<kAllTechniques[1], double>() &&
                  runDemo<kAllTechniques[2], double>() && runDemo<kAllTechniques[3], double>() &&
                  runDemo<kAllTechniques[4], double>() && runDemo<kAllTechniques[5], double>() &&
                  runDemo<kAllTechniques[0], float>() && runDemo<kAllTechniques[1], float>() &&
                  runDemo<kAllTechniques[2], float>() && runDemo<kAllTechniques[3], float>() &&
                  runDemo<kAllTechniques[4], float>() && runDemo<kAllTechniques[5], float>();
#else
  const bool ok = runDemo<kAllTechniques[VSE_DEMO_TECHNIQUE], VSE_DEMO_SCALAR>();
#endif
  Line().s(ok ? "demo: ok" : "demo: FAILED").print();
  return ok ? 0 : 1;
}
