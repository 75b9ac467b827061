// The estimator's process and measurement model: the paper's 3-DOF nonlinear single-track
// model with linear tires and load transfer.
//
//   state       x = [Vx, Vy, r, Fxf, Fxr]   (m/s, m/s, rad/s, N, N)
//   input       u = [delta, ax]             (road-wheel angle rad, m/s^2)
//   measurement y = [Vx, r, ay]             (m/s, rad/s, m/s^2)
//
// Continuous dynamics g(x, u) (eq 14), explicit Euler x+ = x + g dt (eq 26-27), measurement
// h(x, u) (eq 16/28), and their analytic Jacobians (derived here, not taken from the paper's
// appendix, which has typos; tests/model_jacobian_test.cpp checks them against finite differences
// and automatic differentiation). Templated on the scalar so that float, double and
// Eigen::AutoDiffScalar all instantiate it.
//
// Low speed. The tire slip angles divide by Vx. Below `low_speed_threshold` (and whenever Vx < 0,
// reversing) the model switches to a kinematic single-track form: the lateral states relax with
// time constant tau to their kinematic values Vy = Vx lr tan(delta)/L, r = Vx tan(delta)/L, the
// lateral tire forces leave the Vx equation, and ay is predicted as Vx r. Nothing divides by Vx
// there, so Vx = 0 and Vx < 0 are finite. The switch back needs Vx above threshold + hysteresis.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "vse/model/portable_math.hpp"
#include "vse/model/tire.hpp"
#include "vse/model/unroll.hpp"
#include "vse/model/vehicle_params.hpp"

namespace vse::model {

enum class LateralMode : std::uint8_t { kDynamic = 0, kKinematic = 1 };

struct ModelOptions {
  double low_speed_threshold = 3.0;      // m/s: below it, kinematic mode (see file comment)
  double low_speed_hysteresis = 0.5;     // m/s: back to dynamic above threshold + this
  double kinematic_time_constant = 0.1;  // s: relaxation of Vy, r to their kinematic values
  double max_steering_angle = 1.0;       // rad road wheel: inputs beyond it are clamped
  // Guard for sigma points or linearisation points that dip below the threshold while the mean
  // is in dynamic mode: slip angles divide by max(Vx, this), never by less.
  double min_divisor_speed = 0.5;  // m/s
};

template <typename T>
class SingleTrackModel {
 public:
  static constexpr int kStates = 5;
  static constexpr int kMeasurements = 3;
  static constexpr int kInputs = 2;
  enum StateIndex { kVx = 0, kVy = 1, kYawRate = 2, kFxf = 3, kFxr = 4 };
  // Structure the filters exploit (tests/structured_test.cpp checks it): the states from
  // kRandomWalkStart on are random walks, so those rows of F are unit rows; bit j of
  // kTransitionColumns[i] says whether F(i, j) can be non-zero (in either lateral mode: the
  // body-frame forces do not move Vy and r directly, so F(kVy, kFxr) = F(kYawRate, kFxr) = 0);
  // measurement i reads state kUnitMeasurement[i] alone (a unit row of H), or is a dense row (-1)
  // whose possible non-zeros are the bits of kMeasurementColumns[i] (ay does not depend on Fxr).
  static constexpr int kRandomWalkStart = kFxf;
  static constexpr std::uint8_t kTransitionColumns[kStates] = {0b11111, 0b01111, 0b01111,
                                                               1u << kFxf, 1u << kFxr};
  static constexpr int kUnitMeasurement[3] = {kVx, kYawRate, -1};
  static constexpr std::uint8_t kMeasurementColumns[3] = {1u << kVx, 1u << kYawRate, 0b01111};
  enum MeasurementIndex { kMeasVx = 0, kMeasYawRate = 1, kMeasAy = 2 };
  enum InputIndex { kSteer = 0, kAx = 1 };

  // The filter keeps forces in kN internally so that all states have comparable magnitude
  // (matters for the float build); the model itself is SI.
  static constexpr double kStateScale[kStates] = {1.0, 1.0, 1.0, 1000.0, 1000.0};

  using Scalar = T;
  using State = Eigen::Matrix<T, kStates, 1>;
  using StateMatrix = Eigen::Matrix<T, kStates, kStates>;
  using Measurement = Eigen::Matrix<T, kMeasurements, 1>;
  using MeasurementMatrix = Eigen::Matrix<T, kMeasurements, kStates>;
  using Input = Eigen::Matrix<T, kInputs, 1>;
  using InputMatrix = Eigen::Matrix<T, kStates, kInputs>;

  // Everything that depends on the input only: computed once a step and shared by f, F, h, H
  // (and by every sigma point of the UKF).
  struct Context {
    T delta;  // road-wheel angle after clamping, rad
    T sin_delta, cos_delta, tan_delta;
    T cf, cr;         // axle cornering stiffness at the current load transfer, N/rad
    AxleLoads<T> fz;  // axle loads of eq 9, N (the input Jacobian's load-transfer path)
    LateralMode mode;
    bool reversing;
    bool steering_clamped;
  };

  SingleTrackModel() : SingleTrackModel(paperVehicle(), ModelOptions{}) {}
  SingleTrackModel(const VehicleParams& vehicle, const ModelOptions& options)
      : vehicle_(vehicle),
        options_(options),
        inv_m_(T(1.0 / vehicle.mass)),
        inv_iz_(T(1.0 / vehicle.yaw_inertia)),
        lf_(T(vehicle.lf)),
        lr_(T(vehicle.lr)),
        inv_l_(T(1.0 / vehicle.wheelbase())),
        inv_tau_(T(1.0 / options.kinematic_time_constant)),
        v_low_(T(options.low_speed_threshold)),
        v_hyst_(T(options.low_speed_hysteresis)),
        v_div_(T(options.min_divisor_speed)),
        max_steer_(T(options.max_steering_angle)),
        loads_(vehicle),
        front_stiffness_(vehicle, true),
        rear_stiffness_(vehicle, false) {}

  const VehicleParams& vehicle() const { return vehicle_; }
  const ModelOptions& options() const { return options_; }

  // vx is the current estimate of Vx; previous is last step's mode (for the hysteresis).
  Context context(const Input& u, const T& vx, LateralMode previous) const {
    Context c{};
    T delta = u(kSteer);
    c.steering_clamped = false;
    if (delta > max_steer_) {
      delta = max_steer_;
      c.steering_clamped = true;
    } else if (delta < -max_steer_) {
      delta = -max_steer_;
      c.steering_clamped = true;
    }
    c.delta = delta;
    c.sin_delta = portable::sin(delta);  // the same bits on every platform (portable_math.hpp)
    c.cos_delta = portable::cos(delta);
    c.tan_delta = c.sin_delta / c.cos_delta;  // |delta| <= max_steering_angle < pi/2
    c.fz = loads_(u(kAx));
    c.cf = front_stiffness_(c.fz.front);
    c.cr = rear_stiffness_(c.fz.rear);
    if (previous == LateralMode::kDynamic) {
      c.mode = (vx < v_low_) ? LateralMode::kKinematic : LateralMode::kDynamic;
    } else {
      c.mode = (vx > v_low_ + v_hyst_) ? LateralMode::kDynamic : LateralMode::kKinematic;
    }
    c.reversing = vx < T(0);
    return c;
  }

  // Lateral tire forces of the dynamic mode (eq 10-12, slip angles to first order in 1/Vx)
  // and their gradients with respect to [Vx, Vy, r]. Always inlined: f and h need only the
  // forces, and the gradients they do not use then cost nothing (left to the compiler's
  // heuristics, the UKF's eleven sigma points paid for them in some builds and not in others).
  struct LateralForces {
    T alpha_f, alpha_r;  // slip angles, rad
    T fyf, fyr;
    T dfyf[3], dfyr[3];
  };

  [[gnu::always_inline]] LateralForces lateralForces(const Context& c, const State& x) const {
    const T vx = x(kVx) > v_div_ ? x(kVx) : v_div_;
    const bool vx_active = x(kVx) > v_div_;  // d(max(Vx, v))/dVx
    const T iv = T(1) / vx;
    const T front_lateral = x(kVy) + lf_ * x(kYawRate);  // lateral velocity of the front axle
    const T rear_lateral = x(kVy) - lr_ * x(kYawRate);
    const T alpha_f = c.delta - front_lateral * iv;
    const T alpha_r = -rear_lateral * iv;
    LateralForces f{};
    f.alpha_f = alpha_f;
    f.alpha_r = alpha_r;
    f.fyf = c.cf * alpha_f;
    f.fyr = c.cr * alpha_r;
    const T iv2 = vx_active ? iv * iv : T(0);
    f.dfyf[0] = c.cf * front_lateral * iv2;
    f.dfyf[1] = -c.cf * iv;
    f.dfyf[2] = -c.cf * lf_ * iv;
    f.dfyr[0] = c.cr * rear_lateral * iv2;
    f.dfyr[1] = -c.cr * iv;
    f.dfyr[2] = c.cr * lr_ * iv;
    return f;
  }

  // f, F, h and H are always inlined: in the EKF's step f and F (and h and H) then share one
  // evaluation of the lateral forces, and the structural zeros of F and H fold away.

  // g(x, u), eq 14 (dynamic) or the kinematic form (file comment).
  [[gnu::always_inline]] State derivative(const Context& c, const State& x) const {
    State g;
    const T vx = x(kVx), vy = x(kVy), r = x(kYawRate), fxf = x(kFxf), fxr = x(kFxr);
    if (c.mode == LateralMode::kDynamic) {
      const LateralForces f = lateralForces(c, x);
      g(kVx) = vy * r + (fxf * c.cos_delta + fxr - f.fyf * c.sin_delta) * inv_m_;
      g(kVy) = -vx * r + (fxf * c.sin_delta + f.fyf * c.cos_delta + f.fyr) * inv_m_;
      g(kYawRate) = (lf_ * (f.fyf * c.cos_delta + fxf * c.sin_delta) - lr_ * f.fyr) * inv_iz_;
    } else {
      g(kVx) = vy * r + (fxf * c.cos_delta + fxr) * inv_m_;
      g(kVy) = (vx * lr_ * c.tan_delta * inv_l_ - vy) * inv_tau_;
      g(kYawRate) = (vx * c.tan_delta * inv_l_ - r) * inv_tau_;
    }
    g(kFxf) = T(0);  // random walk
    g(kFxr) = T(0);
    return g;
  }

  // dg/dx.
  [[gnu::always_inline]] StateMatrix derivativeJacobian(const Context& c, const State& x) const {
    StateMatrix J = StateMatrix::Zero();
    const T vx = x(kVx), vy = x(kVy), r = x(kYawRate);
    if (c.mode == LateralMode::kDynamic) {
      const LateralForces f = lateralForces(c, x);
      for (int j = 0; j < 3; ++j) {
        J(kVx, j) = -c.sin_delta * f.dfyf[j] * inv_m_;
        J(kVy, j) = (c.cos_delta * f.dfyf[j] + f.dfyr[j]) * inv_m_;
        J(kYawRate, j) = (lf_ * c.cos_delta * f.dfyf[j] - lr_ * f.dfyr[j]) * inv_iz_;
      }
      J(kVx, kVy) += r;
      J(kVx, kYawRate) += vy;
      J(kVy, kVx) += -r;
      J(kVy, kYawRate) += -vx;
      J(kVy, kFxf) = c.sin_delta * inv_m_;
      J(kYawRate, kFxf) = lf_ * c.sin_delta * inv_iz_;
    } else {
      J(kVx, kVy) = r;
      J(kVx, kYawRate) = vy;
      J(kVy, kVx) = lr_ * c.tan_delta * inv_l_ * inv_tau_;
      J(kVy, kVy) = -inv_tau_;
      J(kYawRate, kVx) = c.tan_delta * inv_l_ * inv_tau_;
      J(kYawRate, kYawRate) = -inv_tau_;
    }
    J(kVx, kFxf) = c.cos_delta * inv_m_;
    J(kVx, kFxr) = inv_m_;
    return J;
  }

  // f(x, u) = x + g(x, u) dt (eq 26-27).
  [[gnu::always_inline]] State transition(const Context& c, const State& x, const T& dt) const {
    return x + derivative(c, x) * dt;
  }

  // F = I + dg/dx dt, multiplied out only where kTransitionColumns allows a non-zero entry.
  [[gnu::always_inline]] StateMatrix transitionJacobian(const Context& c, const State& x,
                                                        const T& dt) const {
    const StateMatrix J = derivativeJacobian(c, x);
    StateMatrix F = StateMatrix::Identity();
    VSE_UNROLL for (int i = 0; i < kRandomWalkStart; ++i) {
      VSE_UNROLL for (int j = 0; j < kStates; ++j) {
        if (((kTransitionColumns[i] >> j) & 1u) != 0) F(i, j) = J(i, j) * dt;
      }
      F(i, i) += T(1);
    }
    return F;
  }

  // df/du = dg/du dt: how an error in the inputs (sensor readings: steering angle and ax) moves
  // the prediction, so that the filters can count their noise as process noise
  // (FilterConfig::input_noise). Steering enters the slip angle and the force
  // projections; ax enters only through eq 9's load transfer, which changes the cornering
  // stiffnesses. A clamped steering angle or an axle load clamped at zero passes no input change
  // on. The rows of the random-walk states are zero.
  [[gnu::always_inline]] InputMatrix inputJacobian(const Context& c, const State& x,
                                                   const T& dt) const {
    InputMatrix B = InputMatrix::Zero();
    const T vx = x(kVx), fxf = x(kFxf);
    if (c.mode == LateralMode::kDynamic) {
      const LateralForces f = lateralForces(c, x);
      // Fy = C(Fz) alpha: dFy/dax = (dC/dFz)(dFz/dax) alpha; dFyf/d(delta) = Cf.
      const T& transfer = loads_.transferPerAx();
      const T dfyf_dax =
          c.fz.front > T(0) ? -front_stiffness_.loadSlope(c.fz.front) * transfer * f.alpha_f : T(0);
      const T dfyr_dax =
          c.fz.rear > T(0) ? rear_stiffness_.loadSlope(c.fz.rear) * transfer * f.alpha_r : T(0);
      const T along = fxf + c.cf;  // d(Fxf sin + Fyf cos)/d(delta) = (Fxf + Cf) cos - Fyf sin
      const T across = along * c.cos_delta - f.fyf * c.sin_delta;
      B(kVx, kSteer) = -(along * c.sin_delta + f.fyf * c.cos_delta) * inv_m_;
      B(kVy, kSteer) = across * inv_m_;
      B(kYawRate, kSteer) = lf_ * across * inv_iz_;
      B(kVx, kAx) = -c.sin_delta * dfyf_dax * inv_m_;
      B(kVy, kAx) = (c.cos_delta * dfyf_dax + dfyr_dax) * inv_m_;
      B(kYawRate, kAx) = (lf_ * c.cos_delta * dfyf_dax - lr_ * dfyr_dax) * inv_iz_;
    } else {
      const T sec2 = T(1) + c.tan_delta * c.tan_delta;
      B(kVx, kSteer) = -fxf * c.sin_delta * inv_m_;
      B(kVy, kSteer) = vx * lr_ * sec2 * inv_l_ * inv_tau_;
      B(kYawRate, kSteer) = vx * sec2 * inv_l_ * inv_tau_;
    }
    if (c.steering_clamped) B.col(kSteer).setZero();  // d(clamped delta)/d(delta) = 0
    VSE_UNROLL for (int i = 0; i < kRandomWalkStart; ++i) {
      B(i, kSteer) *= dt;
      B(i, kAx) *= dt;
    }
    return B;
  }

  // df/ds for relative errors s = (dCf/Cf, dCr/Cr) of the axle cornering stiffnesses: how a
  // stiffness that is off by a fraction moves the prediction, so that the filters can count the
  // tire model's error as process noise (FilterConfig::stiffness_uncertainty). Fy = C alpha, so
  // dFy/ds = Fy. Zero in the kinematic mode, which has no tire forces, and in the random-walk
  // rows.
  using StiffnessMatrix = Eigen::Matrix<T, kStates, 2>;
  [[gnu::always_inline]] StiffnessMatrix stiffnessJacobian(const Context& c, const State& x,
                                                           const T& dt) const {
    StiffnessMatrix G = StiffnessMatrix::Zero();
    if (c.mode != LateralMode::kDynamic) return G;
    const LateralForces f = lateralForces(c, x);
    const T front = f.fyf * dt, rear = f.fyr * dt;
    G(kVx, 0) = -front * c.sin_delta * inv_m_;
    G(kVy, 0) = front * c.cos_delta * inv_m_;
    G(kYawRate, 0) = lf_ * front * c.cos_delta * inv_iz_;
    G(kVy, 1) = rear * inv_m_;
    G(kYawRate, 1) = -lr_ * rear * inv_iz_;
    return G;
  }

  // d(ay)/ds for the same relative errors: the stiffness error moves the ay prediction (eq 16)
  // as well as the dynamics, so the filters count it in the ay innovation's variance too. Zero
  // in the kinematic mode.
  struct AxlePair {
    T front, rear;
  };
  [[gnu::always_inline]] AxlePair ayStiffnessJacobian(const Context& c, const State& x) const {
    if (c.mode != LateralMode::kDynamic) return {T(0), T(0)};
    const LateralForces f = lateralForces(c, x);
    return {f.fyf * c.cos_delta * inv_m_, f.fyr * inv_m_};
  }

  // The linear tire's relative stiffness error at the grip each axle uses, on a road of friction
  // 1 / inv_mu: u = |(Fx, Fy)| / (mu Fz) of the estimate, and a tire whose force saturates as
  // F = mu Fz x / sqrt(1 + x^2), x = C alpha / (mu Fz), needs the slip angle u / sqrt(1 - u^2)
  // for it where the linear one needs u. Its secant stiffness is then sqrt(1 - u^2) C, short of
  // C by 1 - sqrt(1 - u^2) = u^2 / (1 + sqrt(1 - u^2)) (the cancellation-free form): 2 % at
  // u = 0.2, 20 % at 0.6, 1 at u >= 1. A Magic Formula tire's deficit is about 0.6 times this
  // (docs/estimator.md), so the bound errs on the safe side; the sqrt keeps it portable.
  [[gnu::always_inline]] AxlePair saturationStiffnessError(const Context& c, const State& x,
                                                           const T& inv_mu) const {
    if (c.mode != LateralMode::kDynamic) return {T(0), T(0)};
    const LateralForces f = lateralForces(c, x);
    const auto deficit = [&inv_mu](const T& fx, const T& fy, const T& fz) {
      if (fz <= T(0)) return T(1);
      const T k = inv_mu / fz;
      const T u2 = (fx * fx + fy * fy) * (k * k);
      return u2 < T(1) ? u2 / (T(1) + std::sqrt(T(1) - u2)) : T(1);
    };
    return {deficit(x(kFxf), f.fyf, c.fz.front), deficit(x(kFxr), f.fyr, c.fz.rear)};
  }

  // h(x, u), eq 16/28.
  [[gnu::always_inline]] Measurement measure(const Context& c, const State& x) const {
    Measurement y;
    y(kMeasVx) = x(kVx);
    y(kMeasYawRate) = x(kYawRate);
    y(kMeasAy) = lateralAcceleration(c, x);
    return y;
  }

  [[gnu::always_inline]] MeasurementMatrix measurementJacobian(const Context& c,
                                                               const State& x) const {
    MeasurementMatrix H = MeasurementMatrix::Zero();
    H(kMeasVx, kVx) = T(1);
    H(kMeasYawRate, kYawRate) = T(1);
    if (c.mode == LateralMode::kDynamic) {
      const LateralForces f = lateralForces(c, x);
      for (int j = 0; j < 3; ++j) H(kMeasAy, j) = (c.cos_delta * f.dfyf[j] + f.dfyr[j]) * inv_m_;
      H(kMeasAy, kFxf) = c.sin_delta * inv_m_;
    } else {
      H(kMeasAy, kVx) = x(kYawRate);
      H(kMeasAy, kYawRate) = x(kVx);
    }
    return H;
  }

  // ay = (Fxf sin d + Fyf cos d + Fyr) / m (eq 16); kinematic mode: Vx r.
  [[gnu::always_inline]] T lateralAcceleration(const Context& c, const State& x) const {
    if (c.mode == LateralMode::kKinematic) return x(kVx) * x(kYawRate);
    const LateralForces f = lateralForces(c, x);
    return (x(kFxf) * c.sin_delta + f.fyf * c.cos_delta + f.fyr) * inv_m_;
  }

 private:
  VehicleParams vehicle_;
  ModelOptions options_;
  T inv_m_, inv_iz_, lf_, lr_, inv_l_, inv_tau_, v_low_, v_hyst_, v_div_, max_steer_;
  AxleLoadModel<T> loads_;
  AxleCorneringStiffness<T> front_stiffness_, rear_stiffness_;
};

}  // namespace vse::model
