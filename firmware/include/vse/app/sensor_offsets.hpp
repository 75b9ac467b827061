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

class SensorOffsetEstimator {
 public:
  // sample_period: the sensor's nominal cycle, s (turns the time constants into counts).
  SensorOffsetEstimator(const OffsetConfig& config, double wheelbase, double sample_period)
      : config_(config),
        wheelbase_(wheelbase),
        window_samples_(countFor(config.time_constant, sample_period)),
        learned_samples_(countFor(config.learned_after, sample_period)),
        settle_ns_(static_cast<std::int64_t>(config.settle_time * 1e9)) {
    yaw_.mean = config.initial_yaw_rate;
    ay_.mean = config.initial_lateral_accel;
  }

  // Once per step. inputs_fresh: speed and steering are current; delta: road-wheel angle, rad.
  // A new yaw-rate or lateral-acceleration sample (has_*) is averaged when the car qualifies.
  void update(std::int64_t now_ns, bool inputs_fresh, double speed, double delta, bool has_yaw,
              double yaw_rate, bool has_ay, double lateral_accel) {
    if (!config_.enabled) return;
    const bool stationary = inputs_fresh && std::fabs(speed) <= config_.max_stationary_speed;
    const bool straight = inputs_fresh && speed >= config_.min_straight_speed &&
                          std::fabs(speed * delta / wheelbase_) <= config_.max_kinematic_yaw_rate;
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

  double yawRate() const {
    return applied(yaw_, config_.initial_yaw_rate, config_.max_yaw_rate_offset);
  }
  double lateralAccel() const {
    return applied(ay_, config_.initial_lateral_accel, config_.max_lateral_accel_offset);
  }
  OffsetState state() const {
    if (yaw_.count == 0 && ay_.count == 0) return OffsetState::kInitial;
    if (!learned(yaw_) || !learned(ay_)) return OffsetState::kLearning;
    if (std::fabs(yaw_.mean) > config_.max_yaw_rate_offset ||
        std::fabs(ay_.mean) > config_.max_lateral_accel_offset) {
      return OffsetState::kLimited;
    }
    return OffsetState::kLearned;
  }
  // Qualifying yaw-rate samples averaged so far.
  std::uint32_t samples() const { return yaw_.count; }

 private:
  struct Average {
    double mean = 0.0;
    std::uint32_t count = 0;
  };

  static std::uint32_t countFor(double seconds, double period) {
    const double n = std::ceil(seconds / period);
    return n < 1.0 ? 1u : static_cast<std::uint32_t>(n);
  }

  void add(Average& a, double x) {
    if (a.count < 0xFFFFFFFFu) ++a.count;
    const std::uint32_t n = a.count < window_samples_ ? a.count : window_samples_;
    a.mean += (x - a.mean) / static_cast<double>(n);
  }

  bool learned(const Average& a) const { return a.count >= learned_samples_; }

  double applied(const Average& a, double initial, double limit) const {
    if (!learned(a)) return initial;
    return a.mean > limit ? limit : (a.mean < -limit ? -limit : a.mean);
  }

  OffsetConfig config_;
  double wheelbase_;
  std::uint32_t window_samples_;
  std::uint32_t learned_samples_;
  std::int64_t settle_ns_;
  std::int64_t since_ns_ = 0;
  bool qualifying_ = false;
  Average yaw_;
  Average ay_;
};

}  // namespace vse::app
