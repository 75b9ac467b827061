// What the bare-metal demonstrations share: text without printf, the instruction count of the
// estimator's step and of the loop iteration from the board's timer, a CAN controller that plays
// a recording from flash, and the lines every demonstration prints.
#pragma once

#include <cmath>
#include <cstdint>

#include "board.hpp"
#include "vse/app/frame_counters.hpp"
#include "vse/hal/can_bus.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::demo {

// One frame of a recording (make_recording.py writes tables of them).
struct RecordedFrame {
  std::uint32_t t_us;  // since the first frame
  std::uint16_t id;
  std::uint8_t len;
  std::uint8_t data[8];
};

// Text without printf (newlib's float formatting allocates). Out of line: inlined at each of the
// printing's calls they took up to 2 KB of the images' flash, which counts as the loop's.
class Line {
 public:
  __attribute__((noinline)) Line& s(const char* t) {
    while (*t != '\0' && n_ < sizeof buf_ - 1) buf_[n_++] = *t++;
    return *this;
  }
  __attribute__((noinline)) Line& u(std::uint64_t v) {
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
  __attribute__((noinline)) Line& f(double v, int decimals) {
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
  __attribute__((noinline)) void print() {
    buf_[n_++] = '\n';
    buf_[n_] = '\0';
    board::write(buf_);
    n_ = 0;
  }

 private:
  char buf_[256];
  std::size_t n_ = 0;
};

// The timer, corrected for the cost of reading it.
inline std::uint32_t g_read_overhead = 0;
inline std::uint64_t g_step_ticks = 0;
// What the demonstration's receiver on the bus takes (decoding the sent frames, the RMSE, the
// digest): not the loop's work, so left out of its iterations.
inline std::uint64_t g_receiver_ticks = 0;
inline std::uint32_t elapsed(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t d = (b - a) & 0x00FFFFFFu;
  return d > g_read_overhead ? d - g_read_overhead : 0;
}

// Exactly 40,001 instructions (a 100-pass loop of 398 NOPs, a subtract and a branch, and the
// counter's set-up), to measure how many instructions the timer's tick is worth.
__attribute__((noinline)) inline void fortyThousandInstructions() {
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

// Calibrates the timer (the cost of reading it) and returns the ticks 40,001 instructions take.
inline std::uint32_t calibrateTimer() {
  g_step_ticks = 0;
  g_receiver_ticks = 0;
  std::uint32_t a = board::ticks();
  g_read_overhead = (board::ticks() - a) & 0x00FFFFFFu;
  a = board::ticks();
  fortyThousandInstructions();
  return elapsed(a, board::ticks());
}

// The estimator with its step timed: the loop runs it like any filter.
template <typename F>
struct TimedFilter : F {
  using F::F;
  const auto& step(const typename F::Input& u, const typename F::Measurement& y) {
    const std::uint32_t a = board::ticks();
    const auto& status = F::step(u, y);
    g_step_ticks += elapsed(a, board::ticks());
    return status;
  }
};

// An FNV-1a digest of the estimate frames a loop sends (VSE_VELOCITY, VSE_YAW_FORCE, VSE_SIGMA,
// VSE_OFFSETS: id, length and bytes): any bit of an estimate, sigma or offset sent differently
// changes it. Status and diagnostics are left out: they carry the frame counters, which depend
// on what else reached the bus.
class EstimateFrameDigest {
 public:
  void add(const hal::CanFrame& f) {
    namespace p = protocol;
    if (f.id != p::kVseVelocity.id && f.id != p::kVseYawForce.id && f.id != p::kVseSigma.id &&
        f.id != p::kVseOffsets.id)
      return;
    for (int shift = 0; shift < 32; shift += 8) mix((f.id >> shift) & 0xFFu);
    mix(f.len);
    for (int i = 0; i < f.len; ++i) mix(f.data[i]);
  }
  std::uint32_t value() const { return value_; }

 private:
  void mix(std::uint32_t byte) { value_ = (value_ ^ byte) * 0x01000193u; }
  std::uint32_t value_ = 0x811C9DC5u;
};

// A CAN controller that plays a recording: one step's frames per loop iteration (those up to
// and including the next frame of the message that steps the filter), and hands what the loop
// sends to `receiver`, a receiver on the bus.
template <typename Receiver>
class RecordedController {
 public:
  RecordedController(const RecordedFrame* frames, std::uint32_t count, std::uint32_t trigger_id,
                     Receiver& receiver)
      : frames_(frames), count_(count), trigger_id_(trigger_id), receiver_(receiver) {}

  bool read(hal::CanFrame& f, std::int64_t& t) {
    if (!released_ || next_ >= count_) return false;
    const RecordedFrame& r = frames_[next_++];
    f = hal::CanFrame{};
    f.id = r.id;
    f.len = r.len;
    for (int i = 0; i < 8; ++i) f.data[i] = r.data[i];
    t = static_cast<std::int64_t>(r.t_us) * 1000;
    if (r.id == trigger_id_) released_ = false;
    return true;
  }
  bool write(const hal::CanFrame& f) {
    const std::uint32_t a = board::ticks();
    receiver_.receive(f);
    // Raw ticks (the receiver and one timer read), unbiased over many calls where a rounded
    // read overhead subtracted at each would not be.
    g_receiver_ticks += (board::ticks() - a) & 0x00FFFFFFu;
    return true;
  }
  hal::BusStatus status() const { return {}; }
  bool exhausted() const { return next_ >= count_; }
  void release() { released_ = true; }

 private:
  const RecordedFrame* frames_;
  std::uint32_t count_;
  std::uint32_t trigger_id_;
  Receiver& receiver_;
  std::uint32_t next_ = 0;
  bool released_ = false;
};

// Plays the whole recording through `loop`, one step at a time, and returns the ticks the loop
// iterations took, less the receiver's.
template <typename Controller, typename Loop>
std::uint64_t playRecording(Controller& controller, Loop& loop) {
  std::uint64_t loop_ticks = 0;
  while (!controller.exhausted()) {
    controller.release();
    const std::uint32_t t0 = board::ticks();
    loop.pump();
    loop_ticks += elapsed(t0, board::ticks());
  }
  return loop_ticks > g_receiver_ticks ? loop_ticks - g_receiver_ticks : 0;
}

// A run's first line: "vse demo: TECHNIQUE, SCALAR" (compare_demo.py keys its figures by it).
inline void printRunHeader(Line& line, const char* technique, bool is_float) {
  line.s("vse demo: ").s(technique).s(", ").s(is_float ? "float" : "double").print();
}

// The lines after a run's own figures: the frame counters, the heap calls and, with a timer,
// the stack and the instructions per step and per loop iteration.
inline void printRunFigures(Line& line, const app::FrameCounters& c, std::uint32_t nop_ticks,
                            std::uint64_t loop_ticks) {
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
  line.s("heap_calls=").u(board::heapCalls()).print();
  if (board::hasTimer()) {
    const double per_tick = nop_ticks > 0 ? 40001.0 / nop_ticks : 0.0;
    line.s("stack_used_bytes=").u(board::stackUsed()).print();
    line.s("instructions_per_tick=")
        .f(per_tick, 2)
        .s(" instructions_per_step=")
        .f(per_tick * static_cast<double>(g_step_ticks) / c.steps, 0)
        .s(" instructions_per_loop_iteration=")
        .f(per_tick * static_cast<double>(loop_ticks) / c.steps, 0)
        .print();
  }
}

}  // namespace vse::demo
