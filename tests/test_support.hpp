// Helpers shared by the tests: a linear model with the estimator's model interface, Gaussian
// sampling from a covariance, chi-square quantiles, covariance checks.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "gaussian_noise.hpp"
#include "vse/estimator/config.hpp"
#include "vse/model/single_track_model.hpp"

namespace vse::test {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;

// x+ = A x + B u, y = C x: the same interface as model::SingleTrackModel, so that the filters
// can be checked against a textbook linear Kalman filter.
template <typename T>
class LinearModel {
 public:
  static constexpr int kStates = 5, kMeasurements = 3, kInputs = 2;
  static constexpr double kStateScale[kStates] = {1.0, 1.0, 1.0, 1.0, 1.0};
  // No structure to exploit: every row of F and H is dense.
  static constexpr int kRandomWalkStart = kStates;
  static constexpr std::uint8_t kTransitionColumns[kStates] = {0x1f, 0x1f, 0x1f, 0x1f, 0x1f};
  static constexpr int kUnitMeasurement[kMeasurements] = {-1, -1, -1};
  static constexpr std::uint8_t kMeasurementColumns[kMeasurements] = {0x1f, 0x1f, 0x1f};
  using Scalar = T;
  using State = Eigen::Matrix<T, 5, 1>;
  using StateMatrix = Eigen::Matrix<T, 5, 5>;
  using Measurement = Eigen::Matrix<T, 3, 1>;
  using MeasurementMatrix = Eigen::Matrix<T, 3, 5>;
  using Input = Eigen::Matrix<T, 2, 1>;
  using InputMatrix = Eigen::Matrix<T, 5, 2>;
  struct Context {
    Input u;
    model::LateralMode mode;
    bool reversing, steering_clamped;
  };

  LinearModel() {
    // A lightly damped oscillator (states 0-1), a decaying state (2) and two random walks
    // (3-4) that drive states 0 and 2, like the force states drive Vx.
    A << 0.99, 0.05, 0.0, 0.01, 0.0,  //
        -0.05, 0.98, 0.0, 0.0, 0.0,   //
        0.0, 0.0, 0.95, 0.0, 0.02,    //
        0.0, 0.0, 0.0, 1.0, 0.0,      //
        0.0, 0.0, 0.0, 0.0, 1.0;
    B << 0.1, 0.0, 0.0, 0.05, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0;
    C << 1.0, 0.0, 0.0, 0.0, 0.0,  //
        0.0, 1.0, 0.0, 0.0, 0.0,   //
        0.0, 0.0, 1.0, 0.0, 0.0;
  }
  Context context(const Input& u, const T&, model::LateralMode) const {
    return {u, model::LateralMode::kDynamic, false, false};
  }
  State transition(const Context& c, const State& x, const T&) const { return A * x + B * c.u; }
  StateMatrix transitionJacobian(const Context&, const State&, const T&) const { return A; }
  Measurement measure(const Context&, const State& x) const { return C * x; }
  MeasurementMatrix measurementJacobian(const Context&, const State&) const { return C; }
  InputMatrix inputJacobian(const Context&, const State&, const T&) const { return B; }

  StateMatrix A;
  Eigen::Matrix<T, 5, 2> B;
  MeasurementMatrix C;
};

// Draws from N(0, cov) with the given noise source.
template <int N>
Eigen::Matrix<double, N, 1> sample(tools::GaussianNoise& noise,
                                   const Eigen::Matrix<double, N, N>& cov) {
  const Eigen::Matrix<double, N, N> L = cov.llt().matrixL();
  Eigen::Matrix<double, N, 1> z;
  for (int i = 0; i < N; ++i) z(i) = noise.normal();
  return L * z;
}

// Chi-square quantile by the Wilson-Hilferty approximation (good to about 1e-3 relative for
// dof >= 3; the tests use it for dof >= 150). z is the standard normal quantile.
inline double chi2Quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  const double c = 1.0 - a + z * std::sqrt(a);
  return dof * c * c * c;
}

template <typename Derived>
bool isSymmetricPositiveDefinite(const Eigen::MatrixBase<Derived>& P) {
  using Mat = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  const Mat Pd = P.template cast<double>();
  if (!Pd.allFinite()) return false;
  if ((Pd - Pd.transpose()).cwiseAbs().maxCoeff() > 0.0) return false;  // exactly symmetric
  return Eigen::LLT<Mat>(Pd).info() == Eigen::Success;
}

// The default tunables; with `both`, the adaptive techniques adapt Q and R as the paper does
// (by default they adapt Q only), so that tests can cover R's adaptation too.
inline estimator::FilterConfig defaultConfigAdapting(bool both) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.adapt_measurement_noise = both;
  return c;
}

// A configuration with every noise diagonal given, gate and adaptation delay off.
inline estimator::FilterConfig linearConfig() {
  estimator::FilterConfig c{};
  c.x0 = {0.5, -0.2, 0.1, 0.0, 0.0};
  c.p0 = {1.0, 1.0, 1.0, 1.0, 1.0};
  c.q0 = {1e-3, 1e-3, 1e-3, 1e-4, 1e-4};
  c.r0 = {1e-2, 2e-2, 5e-3};
  c.gate.enabled = false;
  c.adaptation_start_steps = 0;
  c.bounds.q_floor = {1e-12, 1e-12, 1e-12, 1e-12, 1e-12};
  c.bounds.r_floor = {1e-12, 1e-12, 1e-12};
  c.input_noise = {0.0, 0.0};
  return c;
}

}  // namespace vse::test
