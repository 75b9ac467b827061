// The firmware's deterministic cyclic loop, written against the HAL concepts (vse/hal/can_bus.hpp)
// and an estimator type, so the same code runs on SocketCAN, on a replayed log and on the
// in-memory bus. Each cycle: drain the receive queue; check and decode each frame; latch the
// latest samples; step the estimator with the measurements that are new (a partial update when
// some sensors are stale, predict-only when all are); encode and send the outputs. No heap, no
// exceptions; the loop waits on the bus only where it steps on a frame's arrival.
//
// Time rules (all documented in docs/firmware.md):
// - A message is stale when no frame of it has been accepted for stale_cycles x its DBC cycle
//   time (2.5 x 10 ms: flagged on the third loop cycle of silence).
// - A stale input (steering angle, ax) is held at its last value; after input_hold_ns the output
//   is marked invalid (the filter keeps predicting, so it recovers when the input returns).
// - A cycle that ends after the next deadline is a missed deadline; the loop resynchronises to
//   the next deadline in the future instead of running a burst of catch-up steps.
// - Stepping on the IMU with a timeout (StepTrigger::kImuFrameOrTimeout), the loop steps without
//   the IMU, once a cycle, while it is more than half a cycle late (pumpWithTimeout).
// - Yaw-rate and lateral-acceleration offsets are learned while stationary or driving straight
//   and subtracted before the filter (vse/app/sensor_offsets.hpp).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "vse/app/frame_counters.hpp"
#include "vse/app/input_decoder.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/app/output_encoder.hpp"
#include "vse/app/sensor_offsets.hpp"
#include "vse/estimator/config.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/hal/can_bus.hpp"

namespace vse::app {

enum class StepTrigger : std::uint8_t {
  kPeriodic,  // one step per loop period, on the clock
  kImuFrame,  // one step per accepted IMU frame, on a clock counted in IMU frames: a replayed
              // log gives the same output live and offline, bit for bit
  kImuFrameOrTimeout,  // one step per accepted IMU frame as it arrives, on the clock, and one
                       // per IMU cycle while the IMU is more than half a cycle late
};

struct LoopConfig {
  std::int64_t period_ns = 10'000'000;
  StepTrigger trigger = StepTrigger::kPeriodic;
  double stale_cycles = 2.5;
  std::int64_t input_hold_ns = 200'000'000;
  std::uint8_t e2e_max_delta = 3;  // counter jumps up to this are OK-some-lost
  InputPlausibility plausibility;  // inputs' maximum rates (input_decoder.hpp)
  // Per-IMU-frame modes, when nothing is pending: a bus that can wait (hal::WaitableBus) is waited
  // on until a frame comes, for at most max_wait_ns (a stop request is seen within it); on another
  // bus the loop sleeps poll_ns and looks again. Either way no longer than the IMU's deadline.
  std::int64_t poll_ns = 1'000'000;
  std::int64_t max_wait_ns = 100'000'000;
  std::size_t max_frames_per_cycle = 256;  // bounds a cycle's work on a flooded bus
  OffsetConfig offsets;
};

// How the fusion went over the run: the figures a drive's report quotes.
struct FusionStatistics {
  std::uint32_t steps_with_measurements = 0;  // at least one measurement available
  std::uint32_t gated_steps = 0;              // of those, at least one rejected by the NIS gate
  std::uint32_t nis_count = 0;                // steps with a NIS (some row fused)
  double nis_sum = 0.0;           // double: a float sum would round away a long drive's NIS
  std::uint64_t nis_dof_sum = 0;  // exact, and integer arithmetic on every FPU

  double meanNis() const { return nis_count > 0 ? nis_sum / nis_count : 0.0; }
  double meanNisDof() const {
    return nis_count > 0 ? static_cast<double>(nis_dof_sum) / nis_count : 0.0;
  }
  double gatedFraction() const {
    return steps_with_measurements > 0 ? static_cast<double>(gated_steps) / steps_with_measurements
                                       : 0.0;
  }
};

// A measurement cannot be known better than its signal's resolution: the R floor of each row
// (speed, yaw rate, ay) is at least the quantisation noise variance LSB^2 / 12 of its signal (for
// a sum of signals, the sum of the terms' steps: an upper bound). The RAV4's yaw rate comes in
// 0.244 deg/s steps; without this, adaptation drives its R below what the sensor can resolve and
// the gate then rejects steps of one LSB.
inline std::array<double, 3> quantisationFloors(const InputProtocol& p) {
  const Quantity rows[3] = {Quantity::kSpeed, Quantity::kYawRate, Quantity::kLateralAccel};
  std::array<double, 3> floors{};
  for (int row = 0; row < 3; ++row) {
    const int i = p.messageOf(rows[row]);
    if (i < 0) continue;
    double lsb = 0.0;
    for (int s = 0; s < p.messages[i].signal_count; ++s) {
      const SignalBinding& b = p.messages[i].signals[s];
      if (b.quantity == rows[row])
        lsb += std::fabs(b.to_si * p.messages[i].message->signal(b.signal).factor);
    }
    floors[static_cast<std::size_t>(row)] = lsb * lsb / 12.0;
  }
  return floors;
}

template <hal::CanBus Bus, hal::Clock Clock, typename Filter>
class FirmwareLoop {
 public:
  using T = typename Filter::Scalar;

  FirmwareLoop(Bus& bus, Clock& clock, const LoopConfig& config,
               const estimator::FilterConfig& filter_config, estimator::Technique technique,
               const InputProtocol& protocol = vseInputProtocol())
      : bus_(bus),
        clock_(clock),
        config_(config),
        filter_(filter_config),
        decoder_(protocol, config.e2e_max_delta, config.plausibility),
        offsets_(config.offsets, filter_config.vehicle.lf + filter_config.vehicle.lr,
                 cycleNs(protocol, Quantity::kYawRate) * 1e-9),
        steering_ratio_(static_cast<T>(filter_config.vehicle.steering_ratio)),
        technique_(technique.code()) {
    for (int i = 0; i < protocol.message_count; ++i) {
      const can::MessageDef& m = *protocol.messages[i].message;
      const auto cycle_ns = static_cast<double>(app::cycleNs(m));
      stale_after_ns_[i] = static_cast<std::int64_t>(config.stale_cycles * cycle_ns);
      if (protocol.messages[i].triggers_step)
        trigger_cycle_ns_ = static_cast<std::int64_t>(cycle_ns);
    }
    for (int q = 0; q < kQuantityCount; ++q) {
      message_of_[q] = protocol.messageOf(static_cast<Quantity>(q));
    }
    // Raised on the filter itself: the loop keeps no copy of the configuration.
    filter_.raiseMeasurementFloors(quantisationFloors(protocol));
  }
  // The protocol is referred to, not copied (InputDecoder): a temporary would not outlive the loop.
  FirmwareLoop(Bus&, Clock&, const LoopConfig&, const estimator::FilterConfig&,
               estimator::Technique, InputProtocol&&) = delete;

  // Periodic mode: one cycle at the clock's present time. Returns the frames processed.
  std::size_t cycle() {
    const std::int64_t now = clock_.now();
    const std::size_t n =
        drain([&](const hal::RxFrame& r) { decoder_.process(r.frame, r.timestamp_ns, counters_); });
    step(now);
    return n;
  }

  // Per-IMU-frame mode: processes the pending frames in order, stepping after each accepted
  // IMU frame. Returns the frames processed.
  std::size_t pump() {
    // Every frame is latched at the time of the next step (a frame between two IMU frames
    // belongs to the step the next IMU frame triggers).
    return drain([&](const hal::RxFrame& r) {
      const FrameVerdict v = decoder_.process(r.frame, virtual_now_ + trigger_cycle_ns_, counters_);
      if (v.accepted && v.triggers_step) {
        virtual_now_ += trigger_cycle_ns_;
        step(virtual_now_);
      }
    });
  }

  // IMU-or-timeout mode: processes the pending frames in order, each at its receive time,
  // stepping after each accepted IMU frame; then, if the IMU is late, steps at the deadline: 1.5
  // IMU cycles after the last IMU-triggered step, then every cycle until the IMU is back. An IMU
  // frame within a quarter cycle after such a step is taken as that cycle's frame, late: it is
  // latched for the next step, not stepped (the filter would predict two cycles in one), and
  // counted (late_triggers). Later than that it steps: an IMU back on its old phase after a
  // silence comes half a cycle after the deadline's steps. A deadline that passed before a
  // pending frame came (the loop woke late) is stepped before that frame, at the deadline, as it
  // would have been on time. Returns the frames processed.
  std::size_t pumpWithTimeout() {
    const std::int64_t cycle = trigger_cycle_ns_;
    const std::size_t n = drain([&](const hal::RxFrame& r) {
      if (deadline_armed_ && r.timestamp_ns >= deadline_ns_)
        timeoutStep(deadline_ns_, r.timestamp_ns);
      const FrameVerdict v = decoder_.process(r.frame, r.timestamp_ns, counters_);
      if (!v.accepted || !v.triggers_step) return;
      if (timed_out_ && r.timestamp_ns - last_step_ns_ < cycle / 4) {
        ++counters_.late_triggers;
        return;
      }
      timed_out_ = false;
      stepAt(r.timestamp_ns);
      deadline_ns_ = r.timestamp_ns + cycle + cycle / 2;
    });
    const std::int64_t now = clock_.now();
    if (deadline_armed_ && now >= deadline_ns_) timeoutStep(now, now);
    return n;
  }

  // Runs until stop() is true, or a finite input (a replayed log) is exhausted.
  template <typename Stop>
  void run(Stop&& stop) {
    if (config_.trigger != StepTrigger::kPeriodic) {
      const bool timeouts = config_.trigger == StepTrigger::kImuFrameOrTimeout;
      while (!stop()) {
        const std::size_t n = timeouts ? pumpWithTimeout() : pump();
        if (n == 0 && bus_.endOfInput()) break;
        if (n == 0) waitForInput(timeouts && deadline_armed_);
      }
      return;
    }
    std::int64_t next = clock_.now() + config_.period_ns;
    while (!stop()) {
      clock_.sleepUntil(next);
      if (stop()) break;
      const std::size_t n = cycle();
      if (n == 0 && bus_.endOfInput()) break;
      next = nextDeadline(next, config_.period_ns, clock_.now());
    }
  }

  const FrameCounters& counters() const { return counters_; }
  const FusionStatistics& statistics() const { return statistics_; }
  const SensorOffsetEstimator<T>& offsets() const { return offsets_; }
  const BasicEstimateSnapshot<T>& last() const { return last_; }
  const Filter& filter() const { return filter_; }
  const BasicInputDecoder<T>& decoder() const { return decoder_; }
  std::int64_t staleAfter(int message) const { return stale_after_ns_[message]; }
  // The E2E receiver's view of input message i at time `now`: NOT_AVAILABLE before its first
  // frame, NO_NEW_DATA while it is stale, otherwise the status of its last frame.
  can::E2eStatus e2eStatus(int message, std::int64_t now) const {
    const can::E2eStatus last = decoder_.lastE2eStatus(message);
    if (last == can::E2eStatus::kNotAvailable) return last;
    return fresh(message, now) ? last : can::E2eStatus::kNoNewData;
  }

 private:
  template <typename F>
  std::size_t drain(F&& on_frame) {
    std::size_t total = 0;
    while (total < config_.max_frames_per_cycle) {
      const std::size_t n = bus_.receive(rx_);
      for (std::size_t i = 0; i < n; ++i) on_frame(rx_[i]);
      total += n;
      if (n < rx_.size()) break;
    }
    return total;
  }

  void waitForInput(bool deadline_armed) {
    constexpr bool kWaitable = hal::WaitableBus<Bus>;
    std::int64_t wake = clock_.now() + (kWaitable ? config_.max_wait_ns : config_.poll_ns);
    if (deadline_armed && deadline_ns_ < wake) wake = deadline_ns_;
    if constexpr (kWaitable) {
      bus_.waitForFrame(wake);
    } else {
      clock_.sleepUntil(wake);
    }
  }

  // The deadline one period after `deadline`; if `now` is already past it (the cycle ended late),
  // the first one in the future, counting the missed deadline and the cycles passed over: the
  // loop stays on its time grid and runs no burst of catch-up steps.
  std::int64_t nextDeadline(std::int64_t deadline, std::int64_t period, std::int64_t now) {
    deadline += period;
    if (now >= deadline) {
      ++counters_.missed_deadlines;
      const std::int64_t behind = (now - deadline) / period + 1;
      counters_.skipped_cycles += static_cast<std::uint32_t>(behind);
      deadline += behind * period;
    }
    return deadline;
  }

  // The IMU-or-timeout mode's step without the IMU, at `at`, its deadline having passed by `now`
  // (any further deadline passed by then is counted as missed, pumpWithTimeout's late wake-up).
  void timeoutStep(std::int64_t at, std::int64_t now) {
    timed_out_ = true;
    ++counters_.timeout_steps;
    stepAt(at);
    deadline_ns_ = nextDeadline(deadline_ns_, trigger_cycle_ns_, now);
  }

  void stepAt(std::int64_t t) {
    step(t);
    last_step_ns_ = t;
    deadline_armed_ = true;
  }

  static double cycleNs(const InputProtocol& p, Quantity q) {
    const int i = p.messageOf(q);
    return i >= 0 ? static_cast<double>(app::cycleNs(*p.messages[i].message)) : 10e6;
  }

  int messageOf(Quantity q) const { return message_of_[static_cast<int>(q)]; }

  bool fresh(int message, std::int64_t now) const {
    return message >= 0 && decoder_.acceptedCount(message) > 0 &&
           now - decoder_.lastAccepted(message) <= stale_after_ns_[message];
  }

  bool isNew(Quantity q, std::int64_t now) const {
    return fresh(messageOf(q), now) &&
           decoder_.sample(q).sequence != used_sequence_[static_cast<int>(q)];
  }

  void step(std::int64_t now) {
    BasicEstimateSnapshot<T>& e = last_;
    e.technique = technique_;
    std::uint8_t validity = 0;
    const bool steering_fresh = fresh(messageOf(Quantity::kSteeringWheelAngle), now);
    const bool imu_fresh = fresh(messageOf(Quantity::kLongitudinalAccel), now);
    const bool speed_fresh = fresh(messageOf(Quantity::kSpeed), now);
    if (steering_fresh) validity |= kValidSteeringFresh;
    if (imu_fresh) validity |= kValidImuFresh;
    if (speed_fresh) validity |= kValidSpeedFresh;
    const bool now_fresh[3] = {steering_fresh, imu_fresh, speed_fresh};
    for (int i = 0; i < 3; ++i) {
      if (was_fresh_[i] && !now_fresh[i]) ++counters_.stale_events;
      was_fresh_[i] = now_fresh[i];
    }

    const auto& steer = decoder_.sample(Quantity::kSteeringWheelAngle);
    const auto& ax = decoder_.sample(Quantity::kLongitudinalAccel);
    if (steer.sequence == 0 || ax.sequence == 0) {
      // No input yet: nothing to predict with. Report, do not step.
      e.mode = UpdateMode::kNotStepped;
      e.validity = validity;
      snapshotState();
      emit();
      return;
    }
    if (!started_) start();

    using Input = typename Filter::Input;
    // All in the filter's scalar, the latch too: on a single-precision FPU double is software
    // (this division was some 500 instructions a step on the Cortex-M4F, the offset learning
    // 958-1,751).
    const T delta = steer.value / steering_ratio_;
    const Input u(delta, ax.value);
    const Quantity rows[3] = {Quantity::kSpeed, Quantity::kYawRate, Quantity::kLateralAccel};
    bool row_new[3];
    for (int i = 0; i < 3; ++i) row_new[i] = isNew(rows[i], now);
    const auto speed = decoder_.sample(Quantity::kSpeed).value;
    const auto yaw_raw = decoder_.sample(Quantity::kYawRate).value;
    const auto ay_raw = decoder_.sample(Quantity::kLateralAccel).value;
    offsets_.update(now, steering_fresh && speed_fresh, speed, delta, row_new[1], yaw_raw,
                    row_new[2], ay_raw);
    const T corrected[3] = {speed, yaw_raw - offsets_.yawRate(), ay_raw - offsets_.lateralAccel()};
    typename Filter::Measurement y;
    for (int i = 0; i < 3; ++i) {
      if (row_new[i]) {
        y.value(i) = corrected[i];
        y.present = static_cast<std::uint8_t>(y.present | (1u << i));
        used_sequence_[static_cast<int>(rows[i])] = decoder_.sample(rows[i]).sequence;
      }
    }
    const auto& status = filter_.step(u, y);
    ++counters_.steps;
    if (status.fused != 0) last_fused_ns_ = now;
    record(status);

    const bool inputs_held = !steering_fresh || !imu_fresh;
    const bool inputs_expired =
        now - steer.time_ns > config_.input_hold_ns || now - ax.time_ns > config_.input_hold_ns;
    const bool unobserved = now - last_fused_ns_ > config_.input_hold_ns;
    if (inputs_held) validity |= kValidInputHeld;
    if (!inputs_expired && !unobserved && !status.has(estimator::kReset)) {
      validity |= kValidEstimate;
    }
    e.mode = y.present == 0   ? UpdateMode::kPredictOnly
             : y.present == 7 ? UpdateMode::kFull
                              : UpdateMode::kPartial;
    e.validity = validity;
    e.faults = status.faults;
    e.nis = status.nis;
    e.nis_dof = status.nis_dof;
    e.reset_count = status.reset_count;
    snapshotState();
    emit();
  }

  template <typename Status>
  void record(const Status& status) {
    FusionStatistics& s = statistics_;
    if (status.available == 0) return;
    ++s.steps_with_measurements;
    if (status.rejected != 0) ++s.gated_steps;
    if (status.nis_dof > 0) {
      ++s.nis_count;
      s.nis_sum += static_cast<double>(status.nis);
      s.nis_dof_sum += status.nis_dof;
    }
  }

  // The first step starts from the measured speed when there is one (not the configured x0).
  void start() {
    started_ = true;
    const auto& v = decoder_.sample(Quantity::kSpeed);
    if (v.sequence > 0) filter_.restartFrom(0, static_cast<double>(v.value));
    last_fused_ns_ = 0;
  }

  void snapshotState() {
    BasicEstimateSnapshot<T>& e = last_;
    const auto x = filter_.state();
    e.vx = x(0);
    e.vy = x(1);
    e.yaw_rate = x(2);
    e.fxf = x(3);
    e.fxr = x(4);
    e.sideslip = filter_.sideslip();
    e.sd_sideslip = filter_.sideslipStandardDeviation();
    e.sd_vx = filter_.standardDeviation(0);
    e.sd_vy = filter_.standardDeviation(1);
    e.sd_yaw_rate = filter_.standardDeviation(2);
    e.sd_fxf = filter_.standardDeviation(3);
    e.sd_fxr = filter_.standardDeviation(4);
    e.yaw_rate_offset = offsets_.yawRate();
    e.lateral_accel_offset = offsets_.lateralAccel();
    e.offset_state = offsets_.state();
    e.offset_samples = offsets_.samples();
  }

  void emit() {
    hal::CanFrame frames[kOutputFrames];
    last_.validity = encoder_.encode(last_, counters_, bus_.status(), frames);
    for (const hal::CanFrame& f : frames) {
      if (bus_.send(f) == hal::SendResult::kSent) {
        ++counters_.sent;
      } else {
        ++counters_.send_dropped;
      }
    }
  }

  Bus& bus_;
  Clock& clock_;
  LoopConfig config_;
  Filter filter_;
  BasicInputDecoder<T> decoder_;
  SensorOffsetEstimator<T> offsets_;
  OutputEncoder encoder_;
  FrameCounters counters_;
  FusionStatistics statistics_;
  BasicEstimateSnapshot<T> last_;
  // Frames are drained in batches of 8 (192 bytes): a microcontroller's RAM is counted in kB, and
  // a batch only bounds one receive call, not how many frames a cycle takes.
  std::array<hal::RxFrame, 8> rx_{};
  std::int64_t stale_after_ns_[kMaxInputMessages] = {};
  std::int64_t trigger_cycle_ns_ = 10'000'000;
  std::int64_t virtual_now_ = 0;
  std::int64_t last_step_ns_ = 0;  // IMU-or-timeout mode: the last step, and the next deadline
  std::int64_t deadline_ns_ = 0;
  bool deadline_armed_ = false;  // from the first step on
  bool timed_out_ = false;       // the last step was the deadline's
  std::int64_t last_fused_ns_ = 0;
  T steering_ratio_;  // handwheel / road-wheel angle
  std::uint32_t used_sequence_[kQuantityCount] = {};
  bool was_fresh_[3] = {};
  bool started_ = false;
  std::uint8_t technique_;
  int message_of_[kQuantityCount] = {};
};

}  // namespace vse::app
