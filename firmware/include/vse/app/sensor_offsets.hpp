// Yaw-rate and lateral-acceleration sensor offsets, learned in the application and removed
// before the filter: the paper's 5-state model has no bias state, and a production yaw-rate
// sensor reads a few tenths of a deg/s off zero (the RAV4 of docs/real-data.md: -0.37 deg/s).
//
// The offset is the average sensor reading while the true value is known to be zero:
//   stationary  |speed| <= max_stationary_speed, or
//   straight    speed >= min_straight_speed and the kinematic yaw rate of the steering,
//               |speed * delta / wheelbase|, <= max_kinematic_yaw_rate,
// each held for settle_time first, so that the end of a turn is not taken for straight driving.
// The average is a running mean over the first time_constant of qualifying samples and an
// exponential average over that span afterwards (a fading memory, so a drifting offset is
// followed). It is applied once learned_after of samples has been seen; before, the profile's
// initial values are applied. Heap-free, I/O-free.
//
// T is the arithmetic's type: the firmware loop's scalar, so that a build whose filter runs in
// float (a single-precision FPU, where double is software) learns the offsets in float too. The
// configuration stays double and is converted once, here.
#pragma once

#include <cmath>
#include <cstdint>

namespace vse::app {

struct OffsetConfig {
  bool enabled = true;
  double min_straight_speed = 5.0;        // m/s
  double max_kinematic_yaw_rate = 0.005;  // rad/s (0.29 deg/s)
  double max_stationary_speed = 0.1;      // m/s
  double settle_time = 1.0;               // s
  double time_constant = 30.0;            // s of qualifying samples
  double learned_after = 5.0;             // s of qualifying samples
  double max_yaw_rate_offset = 0.035;     // rad/s (2 deg/s): a larger offset is clamped, flagged
  double max_lateral_accel_offset = 1.0;  // m/s^2
  double initial_yaw_rate = 0.0;          // rad/s, applied until learned (e.g. from the last drive)
  double initial_lateral_accel = 0.0;     // m/s^2
};

// Goes on the bus (VSE_STATUS OffsetState): stable values.
enum class OffsetState : std::uint8_t {
  kInitial = 0,   // the initial values are applied (disabled, or nothing learned yet)
  kLearning = 1,  // qualifying samples are being averaged; the initial values still applied
  kLearned = 2,   // the learned offsets are applied
  kLimited = 3,   // a learned offset exceeded its limit: applied clamped (a sensor fault?)
};

template <typename T = double>
class SensorOffsetEstimator {
 public:
  // sample_period: the sensor's nominal cycle, s (turns the time constants into counts).
  SensorOffsetEstimator(const OffsetConfig& config, double wheelbase, double sample_period)
      : enabled_(config.enabled),
        min_straight_speed_(static_cast<T>(config.min_straight_speed)),
        max_kinematic_yaw_rate_(static_cast<T>(config.max_kinematic_yaw_rate)),
        max_stationary_speed_(static_cast<T>(config.max_stationary_speed)),
        max_yaw_rate_offset_(static_cast<T>(config.max_yaw_rate_offset)),
        max_lateral_accel_offset_(static_cast<T>(config.max_lateral_accel_offset)),
        initial_yaw_rate_(static_cast<T>(config.initial_yaw_rate)),
        initial_lateral_accel_(static_cast<T>(config.initial_lateral_accel)),
        wheelbase_(static_cast<T>(wheelbase)),
        window_samples_(countFor(config.time_constant, sample_period)),
        learned_samples_(countFor(config.learned_after, sample_period)),
        settle_ns_(static_cast<std::int64_t>(config.settle_time * 1e9)) {
    yaw_.mean = initial_yaw_rate_;
    ay_.mean = initial_lateral_accel_;
  }

  // Once per step. inputs_fresh: speed and steering are current; delta: road-wheel angle, rad.
  // A new yaw-rate or lateral-acceleration sample (has_*) is averaged when the car qualifies.
  void update(std::int64_t now_ns, bool inputs_fresh, T speed, T delta, bool has_yaw, T yaw_rate,
              bool has_ay, T lateral_accel) {
    if (!enabled_) return;
    const bool stationary = inputs_fresh && std::fabs(speed) <= max_stationary_speed_;
    const bool straight = inputs_fresh && speed >= min_straight_speed_ &&
                          std::fabs(speed * delta / wheelbase_) <= max_kinematic_yaw_rate_;
    if (!stationary && !straight) {
      qualifying_ = false;
      return;
    }
    if (!qualifying_) {
      qualifying_ = true;
      since_ns_ = now_ns;
    }
    if (now_ns - since_ns_ < settle_ns_) return;
    if (has_yaw) add(yaw_, yaw_rate);
    if (has_ay) add(ay_, lateral_accel);
  }

  T yawRate() const { return applied(yaw_, initial_yaw_rate_, max_yaw_rate_offset_); }
  T lateralAccel() const { return applied(ay_, initial_lateral_accel_, max_lateral_accel_offset_); }
  OffsetState state() const {
    if (yaw_.count == 0 && ay_.count == 0) return OffsetState::kInitial;
    if (!learned(yaw_) || !learned(ay_)) return OffsetState::kLearning;
    if (std::fabs(yaw_.mean) > max_yaw_rate_offset_ ||
        std::fabs(ay_.mean) > max_lateral_accel_offset_) {
      return OffsetState::kLimited;
    }
    return OffsetState::kLearned;
  }
  // Qualifying yaw-rate samples averaged so far.
  std::uint32_t samples() const { return yaw_.count; }

 private:
  struct Average {
    T mean = 0;
    std::uint32_t count = 0;
  };

  static std::uint32_t countFor(double seconds, double period) {
    const double n = std::ceil(seconds / period);
    return n < 1.0 ? 1u : static_cast<std::uint32_t>(n);
  }

  void add(Average& a, T x) {
    if (a.count < 0xFFFFFFFFu) ++a.count;
    const std::uint32_t n = a.count < window_samples_ ? a.count : window_samples_;
    a.mean += (x - a.mean) / static_cast<T>(n);
  }

  bool learned(const Average& a) const { return a.count >= learned_samples_; }

  T applied(const Average& a, T initial, T limit) const {
    if (!learned(a)) return initial;
    return a.mean > limit ? limit : (a.mean < -limit ? -limit : a.mean);
  }

  bool enabled_;
  T min_straight_speed_;        // m/s
  T max_kinematic_yaw_rate_;    // rad/s
  T max_stationary_speed_;      // m/s
  T max_yaw_rate_offset_;       // rad/s
  T max_lateral_accel_offset_;  // m/s^2
  T initial_yaw_rate_;          // rad/s
  T initial_lateral_accel_;     // m/s^2
  T wheelbase_;                 // m
  std::uint32_t window_samples_;
  std::uint32_t learned_samples_;
  std::int64_t settle_ns_;
  std::int64_t since_ns_ = 0;
  bool qualifying_ = false;
  Average yaw_;
  Average ay_;
};

}  // namespace vse::app
