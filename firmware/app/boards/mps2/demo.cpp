// The bare-metal demonstration: a recorded double lane change (tests/data/dlc_8s.candump, in
// flash) goes through the firmware loop exactly as on a car: a CAN controller (here one that
// plays the recording) -> ControllerBus -> FirmwareLoop (decode, E2E, step, encode, send). What
// the loop sends is decoded as a receiver on the bus would, and compared with the simulation's
// truth. It prints the RMSE, the loop's counters, the heap calls (none), the stack used and,
// with a timer, the instructions per estimator step and per loop iteration.
//
// Built for the MPS2 boards (board_mps2.cpp) and for the host (board_host.cpp): the host's
// printed figures are the reference the target's are compared with (docs/targets.md).
#include <cmath>
#include <cstdint>

#include "board.hpp"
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

// --- text without printf (newlib's float formatting allocates) ---
class Line {
 public:
  Line& s(const char* t) {
    while (*t != '\0' && n_ < sizeof buf_ - 1) buf_[n_++] = *t++;
    return *this;
  }
  Line& u(std::uint64_t v) {
    char d[24];
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0 && n_ < sizeof buf_ - 1) buf_[n_++] = d[--k];
    return *this;
  }
  // Fixed point with `decimals` digits (|v| < 1.8e10).
  Line& f(double v, int decimals) {
    if (v < 0) {
      s("-");
      v = -v;
    }
    std::uint64_t scale = 1;
    for (int i = 0; i < decimals; ++i) scale *= 10;
    const auto x = static_cast<std::uint64_t>(std::llround(v * static_cast<double>(scale)));
    u(x / scale);
    if (decimals == 0) return *this;
    s(".");
    char d[24];
    std::uint64_t frac = x % scale;
    for (int i = decimals - 1; i >= 0; --i, frac /= 10) d[i] = static_cast<char>('0' + frac % 10);
    for (int i = 0; i < decimals && n_ < sizeof buf_ - 1; ++i) buf_[n_++] = d[i];
    return *this;
  }
  void print() {
    buf_[n_++] = '\n';
    buf_[n_] = '\0';
    vse::board::write(buf_);
    n_ = 0;
  }

 private:
  char buf_[256];
  std::size_t n_ = 0;
};

// The timer, corrected for the cost of reading it.
std::uint32_t g_read_overhead = 0;
std::uint64_t g_step_ticks = 0;
std::uint32_t elapsed(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t d = (b - a) & 0x00FFFFFFu;
  return d > g_read_overhead ? d - g_read_overhead : 0;
}

// Exactly 40,001 instructions (a 100-pass loop of 398 NOPs, a subtract and a branch, and the
// counter's set-up), to measure how many instructions the timer's tick is worth.
__attribute__((noinline)) void fortyThousandInstructions() {
#if defined(__arm__)
  asm volatile(
      "movs r0, #100\n"
      "1:\n"
      ".rept 398\n nop\n .endr\n"
      "subs r0, r0, #1\n"
      "bne 1b\n" ::
          : "r0", "cc");
#endif
}

// The estimator with its step timed: the loop runs it like any filter.
template <typename F>
struct TimedFilter : F {
  using F::F;
  const auto& step(const typename F::Input& u, const typename F::Measurement& y) {
    const std::uint32_t a = vse::board::ticks();
    const auto& status = F::step(u, y);
    g_step_ticks += elapsed(a, vse::board::ticks());
    return status;
  }
};

// A CAN controller that plays the recording: one IMU period per loop iteration (the frames up
// to and including the next IMU frame), and a receiver of what the loop sends.
class RecordedController {
 public:
  bool read(vse::hal::CanFrame& f, std::int64_t& t) {
    if (!released_ || next_ >= kFrames) return false;
    const vse::demo::RecordedFrame& r = vse::demo::kRecordedFrames[next_++];
    f = vse::hal::CanFrame{};
    f.id = r.id;
    f.len = r.len;
    for (int i = 0; i < 8; ++i) f.data[i] = r.data[i];
    t = static_cast<std::int64_t>(r.t_us) * 1000;
    if (r.id == p::kVseImu.id) released_ = false;
    return true;
  }
  bool write(const vse::hal::CanFrame& f) {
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
    ++sent_;
    return true;
  }
  vse::hal::BusStatus status() const { return {}; }
  bool exhausted() const { return next_ >= kFrames; }
  void release() { released_ = true; }
  int steps() const { return step_; }
  double betaRmse() const { return std::sqrt(beta_sq_ / step_); }
  double yawRateRmse() const { return std::sqrt(r_sq_ / step_); }

 private:
  static constexpr std::uint32_t kFrames =
      sizeof(vse::demo::kRecordedFrames) / sizeof(vse::demo::kRecordedFrames[0]);
  std::uint32_t next_ = 0;
  bool released_ = false;
  int step_ = 0;
  double beta_sq_ = 0.0, r_sq_ = 0.0;
  std::uint32_t sent_ = 0;
};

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
  using Filter =
      TimedFilter<vse::estimator::FilterFor<kTechnique.filter, kTechnique.adapt, Scalar>>;
  using Bus = vse::hal::ControllerBus<RecordedController>;
  using Loop = vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, Filter>;
  // Static: sized at compile time, in .bss, not on the stack.
  static RecordedController controller;
  static Bus bus(controller);
  static vse::hal::ManualClock clock{0};
  static Loop loop(bus, clock, loopConfig(), filterConfig(), kTechnique);
  g_step_ticks = 0;

  Line line;
  // Calibration: the cost of reading the timer, and instructions per tick.
  std::uint32_t a = vse::board::ticks();
  g_read_overhead = (vse::board::ticks() - a) & 0x00FFFFFFu;
  a = vse::board::ticks();
  fortyThousandInstructions();
  const std::uint32_t nop_ticks = elapsed(a, vse::board::ticks());

  std::uint64_t loop_ticks = 0;
  while (!controller.exhausted()) {
    controller.release();
    const std::uint32_t t0 = vse::board::ticks();
    loop.pump();
    loop_ticks += elapsed(t0, vse::board::ticks());
  }

  const vse::app::FrameCounters& c = loop.counters();
  line.s("vse demo: ")
      .s(kTechnique.name().data())
      .s(", ")
      .s(sizeof(Scalar) == 4 ? "float" : "double")
      .print();
  line.s("steps=")
      .u(c.steps)
      .s(" beta_rmse_rad=")
      .f(controller.betaRmse(), 9)
      .s(" r_rmse_rad_s=")
      .f(controller.yawRateRmse(), 9)
      .print();
  line.s("received=")
      .u(c.received)
      .s(" accepted=")
      .u(c.accepted)
      .s(" rejected=")
      .u(c.rejectedTotal())
      .s(" sent=")
      .u(c.sent)
      .s(" send_dropped=")
      .u(c.send_dropped)
      .s(" balanced=")
      .s(c.balanced() ? "yes" : "no")
      .print();
  line.s("heap_calls=").u(vse::board::heapCalls()).print();
  if (vse::board::hasTimer()) {
    const double per_tick = nop_ticks > 0 ? 40001.0 / nop_ticks : 0.0;
    line.s("stack_used_bytes=").u(vse::board::stackUsed()).print();
    line.s("instructions_per_tick=")
        .f(per_tick, 2)
        .s(" instructions_per_step=")
        .f(per_tick * static_cast<double>(g_step_ticks) / c.steps, 0)
        .s(" instructions_per_loop_iteration=")
        .f(per_tick * static_cast<double>(loop_ticks) / c.steps, 0)
        .print();
  }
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
