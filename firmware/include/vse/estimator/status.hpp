// The record every estimator step leaves behind (after PX4 EKF2's innovation/fault status):
// which measurements were available, fused or rejected, their innovations, variances and test
// ratios, the NIS, and a fault bitfield.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "vse/model/single_track_model.hpp"

namespace vse::estimator {

// Fault and condition bits of StepStatus::faults. Stable values: they go on the bus.
enum Fault : std::uint32_t {
  kFaultNone = 0,
  kInputNonFinite = 1u << 0,        // delta or ax NaN/Inf: the last valid input was held
  kInputClamped = 1u << 1,          // |delta| beyond ModelOptions::max_steering_angle
  kMeasurementNonFinite = 1u << 2,  // a measurement flagged present was NaN/Inf: not fused
  kLowSpeed = 1u << 3,              // kinematic lateral model (Vx below threshold)
  kReversing = 1u << 4,             // Vx < 0 (always kinematic)
  kFactorisationFailed = 1u << 5,   // innovation covariance not positive definite: no update
  kCovarianceClamped = 1u << 6,     // a P diagonal hit its ceiling and was scaled back
  kNoiseFallback = 1u << 7,         // adapted Q or R lost definiteness: fault-tolerant form used
  kNoiseClamped = 1u << 8,          // an adapted Q or R diagonal hit a floor or ceiling
  kGateRejected = 1u << 9,          // at least one available measurement failed the NIS gate
  kGateOverride = 1u << 10,         // a row fused ungated after too many rejected steps
  kStateNonFinite = 1u << 11,       // state or P became non-finite (kReset follows)
  kReset = 1u << 12,                // reset this step: non-finite, or P not repairable
  kCovarianceRepaired = 1u << 13,   // P lost definiteness to rounding: jitter was added
  kPredictOnly = 1u << 14,          // no measurement fused in this step
};

// Bit i of the masks below refers to measurement i (model order: Vx, r, ay).
template <typename T, int M = 3>
struct StepStatus {
  std::uint32_t steps_since_reset = 0;
  std::uint32_t reset_count = 0;
  std::uint32_t faults = 0;
  std::uint8_t available = 0;  // present and finite
  std::uint8_t fused = 0;
  std::uint8_t rejected = 0;  // available but rejected by the gate
  std::uint8_t nis_dof = 0;   // number of rows in the NIS below
  std::uint16_t consecutive_rejections = 0;
  model::LateralMode mode = model::LateralMode::kDynamic;
  T nis = T(0);                   // normalised innovation squared of the fused rows
  T innovation[M] = {};           // y - h(x-), measurement units
  T innovation_variance[M] = {};  // diagonal of S
  T test_ratio[M] = {};           // innovation^2 / (S_ii * chi2 one-dof gate); > 1 fails

  bool has(Fault f) const { return (faults & f) != 0; }
};

// The mask with all M measurement rows set.
template <int M>
inline constexpr std::uint8_t kAllRows = static_cast<std::uint8_t>((1u << M) - 1u);

// A measurement vector with a presence mask (bit i set: component i has a sample this step).
template <typename T, int M = 3>
struct MeasurementSample {
  Eigen::Matrix<T, M, 1> value = Eigen::Matrix<T, M, 1>::Zero();
  std::uint8_t present = 0;

  static MeasurementSample all(const Eigen::Matrix<T, M, 1>& v) { return {v, kAllRows<M>}; }
  static MeasurementSample none() { return {}; }
};

inline constexpr int popcount(std::uint8_t mask) {
  int n = 0;
  for (; mask != 0; mask = static_cast<std::uint8_t>(mask & (mask - 1))) ++n;
  return n;
}

}  // namespace vse::estimator
