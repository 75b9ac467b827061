// What the EKF and the UKF share: state and covariances in scaled coordinates, configuration,
// input and measurement validation, the NIS gate, the post-step checks and resets, and the
// status record. No virtual functions: Ekf and Ukf derive from it and call it directly.
//
// Scaled coordinates: the filter keeps z = x / s with s = Model::kStateScale (forces in kN), and
// P, Q in the same units, so that float keeps precision (NOTES: the forces are about 1e4 times
// Vy). Everything public is SI.
//
// Resets (kReset): when the state or P becomes non-finite, or P cannot be repaired,
// the filter restarts from its configured x0, P0, Q0, R0 (Vx from the measurement of that step if
// one is available) and the adaptation restarts; reset_count counts them so consumers can
// de-step.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "vse/estimator/config.hpp"
#include "vse/estimator/linalg.hpp"
#include "vse/estimator/noise_adaptation.hpp"
#include "vse/estimator/status.hpp"
#include "vse/model/portable_math.hpp"

namespace vse::estimator {

template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
class FilterCore {
 public:
  using Scalar = T;
  using Model = ModelT<T>;
  static constexpr int N = Model::kStates;
  static constexpr int M = Model::kMeasurements;
  static constexpr int U = Model::kInputs;
  using StateVector = Eigen::Matrix<T, N, 1>;
  using StateMatrix = Eigen::Matrix<T, N, N>;
  using MeasurementVector = Eigen::Matrix<T, M, 1>;
  using MeasurementMatrix = Eigen::Matrix<T, M, M>;
  using MeasurementJacobian = Eigen::Matrix<T, M, N>;
  using GainMatrix = Eigen::Matrix<T, N, M>;
  using Input = typename Model::Input;
  using Context = typename Model::Context;
  using Measurement = MeasurementSample<T, M>;
  using Status = StepStatus<T, M>;
  using Adaptation = AdaptT<T, N, M>;

  FilterCore(const Model& model, const FilterConfig& config) : model_(model) { configure(config); }

  // Applies a configuration and resets to its initial conditions (not counted as a reset).
  void configure(const FilterConfig& c) {
    dt_ = T(c.dt);
    x0_.setZero();
    P0_.setZero();
    Q0_.setZero();
    R0_.setZero();
    const double q_per_step = qPerStep(c);  // Q0 and its bounds are per q_period
    for (int i = 0; i < N; ++i) {
      const double s = Model::kStateScale[i];
      x0_(i) = T(c.x0[i] / s);
      P0_(i, i) = T(c.p0[i] / (s * s));
      Q0_(i, i) = T(c.q0[i] * q_per_step / (s * s));
      limits_.q_floor[i] = T(c.bounds.q_floor[i] * q_per_step / (s * s));
      limits_.q_ceiling[i] = T(c.bounds.q_ceiling[i] * q_per_step / (s * s));
      p_ceiling_[i] = T(c.bounds.p_ceiling[i] / (s * s));
    }
    // R0 is never below its floor, which says what the sensor can resolve (NoiseBounds; the
    // firmware raises it to each signal's quantisation noise): held at R0, as it is by default,
    // R must not trust a sensor beyond that either.
    const std::array<double, M> r0 = effectiveR0(c);
    for (int i = 0; i < M; ++i) {
      R0_(i, i) = T(r0[i]);
      limits_.r_floor[i] = T(c.bounds.r_floor[i]);
      limits_.r_ceiling[i] = T(c.bounds.r_ceiling[i]);
      gate_chi2_[i] = T(c.gate.chi2[i]);
    }
    input_noise_ = false;
    for (int j = 0; j < U; ++j) {
      input_sd_[j] = T(c.input_noise[j]);
      input_noise_ = input_noise_ || c.input_noise[j] != 0.0;
    }
    stiffness_sd_ = T(c.stiffness_uncertainty);
    stiffness_step_scale_ = T(std::sqrt(1.0 / q_per_step));  // exactly 1 at 10 ms
    inv_lowest_friction_ = T(c.lowest_friction > 0.0 ? 1.0 / c.lowest_friction : 0.0);
    counts_stiffness_ = c.stiffness_uncertainty != 0.0 || c.lowest_friction > 0.0;
    limits_.adapt_q = c.adapt_process_noise;
    limits_.adapt_r = c.adapt_measurement_noise;
    limits_.q_diagonal = c.diagonal_q;
    gate_enabled_ = c.gate.enabled;
    max_rejections_ = c.gate.max_consecutive_rejections;
    adaptation_start_ = static_cast<std::uint32_t>(c.adaptation_start_steps);
    if constexpr (Adaptation::kKind == AdaptationKind::kCovarianceMatching) {
      adaptation_.setForgetting(T(c.cm_forgetting));
    }
    restart(x0_);
    status_ = Status{};
  }

  // Moves one state's initial condition (SI) and restarts there, as configure() with that x0
  // would: not counted as a reset, and a later reset() returns there too. The firmware starts
  // from the first measured speed this way, without keeping a copy of the configuration.
  void restartFrom(int state, double value) {
    x0_(state) = T(value / Model::kStateScale[state]);
    restart(x0_);
    status_ = Status{};
  }

  // Raises the measurement-noise floors (SI variances) to at least `floors`, and R0 with them,
  // and restarts: as configure() with those floors would (rounding to T is monotonic).
  void raiseMeasurementFloors(const std::array<double, M>& floors) {
    for (int i = 0; i < M; ++i) {
      const T f = T(floors[static_cast<std::size_t>(i)]);
      if (limits_.r_floor[i] < f) limits_.r_floor[i] = f;
      if (R0_(i, i) < f) R0_(i, i) = f;
    }
    restart(x0_);
    status_ = Status{};
  }

  // Counted reset to the configured initial conditions.
  void reset() {
    restart(x0_);
    ++status_.reset_count;
    status_.steps_since_reset = 0;
  }

  StateVector state() const { return toSI(x_); }
  StateMatrix covariance() const { return toSI(P_); }
  // One entry of the covariance, SI.
  T covariance(int i, int j) const { return P_(i, j) * (scale(i) * scale(j)); }
  StateMatrix processNoise() const { return toSI(Q_); }
  const MeasurementMatrix& measurementNoise() const { return R_; }
  // The diagonal R starts from (and returns to on a reset), SI variances: the configured R0
  // raised to the floors (effectiveR0, raiseMeasurementFloors).
  std::array<double, M> initialMeasurementNoise() const {
    std::array<double, M> r0{};
    for (int i = 0; i < M; ++i) r0[static_cast<std::size_t>(i)] = static_cast<double>(R0_(i, i));
    return r0;
  }
  const Status& status() const { return status_; }
  const Model& model() const { return model_; }
  const Adaptation& adaptation() const { return adaptation_; }
  // The adaptation's bounds: q_* per step in the filter's scaled units, r_* SI.
  const NoiseLimits<T, N, M>& limits() const { return limits_; }
  T dt() const { return dt_; }

  // Standard deviation of state i, SI.
  T standardDeviation(int i) const {
    using std::sqrt;
    return sqrt(P_(i, i)) * scale(i);
  }

  // Sideslip angle beta = atan(Vy / Vx), rad; atan2 on |Vx| so that it is finite at standstill.
  T sideslip() const {
    using std::abs;
    return model::portable::atan2(x_(1) * scale(1), abs(x_(0) * scale(0)));
  }

  // One-sigma of sideslip(), rad: the (Vx, Vy) block of P carried through atan2(Vy, |Vx|) to
  // first order. Infinite at standstill, where the angle is undefined.
  T sideslipStandardDeviation() const {
    using std::abs;
    using std::sqrt;
    const T vx = abs(x_(0) * scale(0));
    const T vy = x_(1) * scale(1);
    const T d = vx * vx + vy * vy;
    if (!(d > T(0))) return std::numeric_limits<T>::infinity();
    const T jx = (x_(0) < T(0) ? vy : -vy) / d;  // d beta / d Vx
    const T jy = vx / d;                         // d beta / d Vy
    const T var =
        jx * jx * covariance(0, 0) + T(2) * jx * jy * covariance(0, 1) + jy * jy * covariance(1, 1);
    return sqrt(var > T(0) ? var : T(0));
  }

 protected:
  static constexpr T scale(int i) { return T(Model::kStateScale[i]); }
  // kScaleRatio[i][j] = scale(j) / scale(i): F in scaled coordinates is D^-1 F D.
  static constexpr auto kScaleRatio = [] {
    std::array<std::array<T, N>, N> r{};
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) r[i][j] = T(Model::kStateScale[j] / Model::kStateScale[i]);
    }
    return r;
  }();

  StateMatrix toSI(const StateMatrix& A) const {
    StateMatrix out;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) out(i, j) = A(i, j) * (scale(i) * scale(j));  // symmetric
    }
    return out;
  }

  StateVector toSI(const StateVector& z) const {
    StateVector x;
    VSE_UNROLL for (int i = 0; i < N; ++i) x(i) = z(i) * scale(i);
    return x;
  }

  StateVector fromSI(const StateVector& x) const {
    StateVector z;
    VSE_UNROLL for (int i = 0; i < N; ++i) z(i) = x(i) / scale(i);
    return z;
  }

  // Jacobians of the model (SI) in scaled coordinates: F_z = S^-1 F S, H_z = H S.
  // The ratios are compile-time constants: the compiler drops the multiplications by 1, and
  // the entries the model declares zero (Model::kTransitionColumns) are left alone.
  void scaleTransitionJacobian(StateMatrix& F) const {
    VSE_UNROLL for (int i = 0; i < N; ++i) {
      VSE_UNROLL for (int j = 0; j < N; ++j) {
        if (((Model::kTransitionColumns[i] >> j) & 1u) != 0) F(i, j) *= kScaleRatio[i][j];
      }
    }
  }
  void scaleMeasurementJacobian(MeasurementJacobian& H) const {
    VSE_UNROLL for (int j = 0; j < N; ++j) {
      VSE_UNROLL for (int i = 0; i < M; ++i) H(i, j) *= scale(j);
    }
  }

  void restart(const StateVector& x0) {
    x_ = x0;
    P_ = P0_;
    Q_ = Q0_;
    R_ = R0_;
    adaptation_.reset();
    last_input_.setZero();
    input_held_ = false;
    mode_ = model::LateralMode::kDynamic;
    posterior_factored_ = false;
    status_.consecutive_rejections = 0;
    for (std::uint16_t& r : row_rejections_) r = 0;
  }

  // The model's contexts of one step. The prediction holds the previous step's input over the
  // interval just ended (eq 26: x(k+1) = x(k) + g(x(k), u(k)) dt, a zero-order hold); the
  // measurement model takes this step's (eq 28: y(k+1) = h(x(k+1), u(k+1))). Predicting with the
  // input of the interval's end instead led the model by a step: on noiseless matched data it
  // cost the fixed EKF a yaw-rate error of 1.4e-3 rad/s on the sine. Right after a (re)start,
  // with no previous input, both are this step's.
  struct StepContext {
    const Context& predict;
    const Context& update;
  };

  // Starts a step: clears the per-step status, validates the input (a non-finite one is replaced
  // by the last valid input) and evaluates the model's context of this step's input.
  StepContext beginStep(const Input& u) {
    status_.faults = 0;
    status_.available = status_.fused = status_.rejected = 0;
    status_.nis = T(0);
    status_.nis_dof = 0;
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      status_.innovation[i] = status_.innovation_variance[i] = status_.test_ratio[i] = T(0);
    }
    Input used = last_input_;
    if (u.allFinite()) {
      used = u;
      last_input_ = u;
    } else {
      status_.faults |= kInputNonFinite;
    }
    current_context_ ^= 1u;  // the two contexts alternate: no copy of the held one
    Context& ctx = contexts_[current_context_];
    ctx = model_.context(used, x_(0) * scale(0), mode_);
    mode_ = ctx.mode;
    status_.mode = ctx.mode;
    if (ctx.mode == model::LateralMode::kKinematic) status_.faults |= kLowSpeed;
    if (ctx.reversing) status_.faults |= kReversing;
    if (ctx.steering_clamped) status_.faults |= kInputClamped;
    const Context& held = input_held_ ? contexts_[current_context_ ^ 1u] : ctx;
    input_held_ = true;
    return {held, ctx};
  }

  // The input sensors' noise as process noise (config.hpp FilterConfig::input_noise):
  // P- += G diag(sd^2) G', G = df/du at the prior estimate x_si (SI) with the prediction's
  // context, in scaled coordinates. The covariance adaptation then estimates the Q beyond this
  // term, since the S it matches includes it. The random-walk rows of G are zero
  // (Model::inputJacobian), so only the block above kRandomWalkStart changes. Nothing when every
  // input's noise is zero.
  [[gnu::always_inline]] void addInputNoise(const Context& ctx, const StateVector& x_si) {
    if (!input_noise_) return;
    const typename Model::InputMatrix G = model_.inputJacobian(ctx, x_si, dt_);
    T g[Model::kRandomWalkStart][U];  // scaled rows of G diag(sd)
    VSE_UNROLL for (int i = 0; i < Model::kRandomWalkStart; ++i) {
      VSE_UNROLL for (int j = 0; j < U; ++j) g[i][j] = G(i, j) * (input_sd_[j] / scale(i));
    }
    addOuterProducts(g);
  }

  // The tire model's error as process noise (config.hpp FilterConfig::stiffness_uncertainty and
  // lowest_friction): P- += Gc diag(sd^2) Gc' q_period / dt, Gc = df/d(dC/C) at the prior
  // estimate (Model::stiffnessJacobian), like the inputs' term above, sd each axle's relative
  // one-sigma: s, or sqrt(s^2 + e^2) with e the linear tire's error at the grip the prior uses
  // (Model::saturationStiffnessError). sd is kept for this step's update. Models without tire
  // stiffnesses (the tests' linear one) have no such term.
  [[gnu::always_inline]] void addStiffnessNoise(const Context& ctx, const StateVector& x_si) {
    if constexpr (requires { model_.stiffnessJacobian(ctx, x_si, dt_); }) {
      if (!counts_stiffness_) return;
      StiffnessSd& sd = step_stiffness_sd_;
      sd = {stiffness_sd_, stiffness_sd_};
      if (inv_lowest_friction_ != T(0)) {
        const auto e = model_.saturationStiffnessError(ctx, x_si, inv_lowest_friction_);
        const T s2 = stiffness_sd_ * stiffness_sd_;
        sd = {std::sqrt(s2 + e.front * e.front), std::sqrt(s2 + e.rear * e.rear)};
      }
      const typename Model::StiffnessMatrix G = model_.stiffnessJacobian(ctx, x_si, dt_);
      const T per_step[2] = {sd.front * stiffness_step_scale_, sd.rear * stiffness_step_scale_};
      T g[Model::kRandomWalkStart][2];  // scaled rows of G diag(sd)
      VSE_UNROLL for (int i = 0; i < Model::kRandomWalkStart; ++i) {
        VSE_UNROLL for (int j = 0; j < 2; ++j) g[i][j] = G(i, j) * (per_step[j] / scale(i));
      }
      addOuterProducts(g);
    }
  }

  // The same error in the ay prediction: S(ay, ay) += (Ga_f sd_f)^2 + (Ga_r sd_r)^2, Ga =
  // d(ay)/d(dC/C) at the predicted state (Model::ayStiffnessJacobian), sd the predict's. Without
  // it, ay pins Vy through a stiffness taken as exact, and sd_beta stays too small however large
  // sd is.
  [[gnu::always_inline]] void addStiffnessMeasurementNoise(const Context& ctx,
                                                           const StateVector& x_si,
                                                           MeasurementMatrix& S) const {
    if constexpr (requires { model_.ayStiffnessJacobian(ctx, x_si); }) {
      if (!counts_stiffness_) return;
      const StiffnessSd& sd = step_stiffness_sd_;
      const auto ga = model_.ayStiffnessJacobian(ctx, x_si);
      const T front = ga.front * sd.front, rear = ga.rear * sd.rear;
      S(Model::kMeasAy, Model::kMeasAy) += front * front + rear * rear;
    }
  }

  // P += g g' on the block above kRandomWalkStart (the random-walk rows of these Jacobians are
  // zero), one triangle computed and mirrored so that P stays exactly symmetric.
  template <int C>
  [[gnu::always_inline]] void addOuterProducts(const T (&g)[Model::kRandomWalkStart][C]) {
    constexpr int D = Model::kRandomWalkStart;
    VSE_UNROLL for (int i = 0; i < D; ++i) {
      VSE_UNROLL for (int k = i; k < D; ++k) {
        T s = T(0);
        VSE_UNROLL for (int j = 0; j < C; ++j) s += g[i][j] * g[k][j];
        P_(i, k) += s;
        if (k != i) P_(k, i) += s;
      }
    }
  }

  std::uint8_t availableMask(const Measurement& y) {
    std::uint8_t mask = 0;
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      if (((y.present >> i) & 1u) == 0) continue;
      if (std::isfinite(y.value(i))) {
        mask = static_cast<std::uint8_t>(mask | (1u << i));
      } else {
        status_.faults |= kMeasurementNonFinite;
      }
    }
    status_.available = mask;
    return mask;
  }

  struct GateResult {
    std::uint8_t mask = 0;  // rows to fuse
    MeasurementMatrix S;    // innovation covariance of those rows, identity elsewhere
    MeasurementMatrix L;    // its Cholesky factor
    MeasurementVector e;    // innovation of those rows, zero elsewhere
  };

  // Chi-square gate on the NIS (config.hpp GateConfig). If the joint test fails, rows whose own
  // one-dof test fails are dropped and the rest is tested again; if no single row is to blame,
  // or all are, the whole update is rejected. A row rejected in more than
  // max_consecutive_rejections steps in a row is fused ungated (kGateOverride): by then it is
  // more likely the estimate than that sensor which is wrong.
  GateResult gate(const MeasurementVector& e_full, const MeasurementMatrix& S_full,
                  std::uint8_t available) {
    std::uint8_t forced = 0;
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      if (((available >> i) & 1u) == 0) continue;
      status_.innovation[i] = e_full(i);
      status_.innovation_variance[i] = S_full(i, i);
      status_.test_ratio[i] = e_full(i) * e_full(i) / (S_full(i, i) * gate_chi2_[0]);
      if (row_rejections_[i] > max_rejections_)
        forced = static_cast<std::uint8_t>(forced | (1u << i));
    }
    GateResult g;
    std::uint8_t mask = available;
    while (mask != 0) {
      if (!factorise(e_full, S_full, mask, g)) return g;
      if (!gate_enabled_ || status_.nis <= gate_chi2_[status_.nis_dof - 1]) break;
      std::uint8_t keep = mask;
      VSE_UNROLL for (int i = 0; i < M; ++i) {
        const std::uint8_t bit = static_cast<std::uint8_t>(1u << i);
        if ((mask & bit) != 0 && (forced & bit) == 0 && !(status_.test_ratio[i] <= T(1))) {
          keep = static_cast<std::uint8_t>(keep & ~bit);
        }
      }
      if (keep == mask) keep = static_cast<std::uint8_t>(mask & forced);  // no single culprit
      if (keep == mask) break;  // only forced rows left: fuse them ungated
      mask = keep;
    }
    g.mask = mask;
    status_.fused = mask;
    status_.rejected = static_cast<std::uint8_t>(available & ~mask);
    if (status_.rejected != 0) status_.faults |= kGateRejected;
    if ((mask & forced) != 0) status_.faults |= kGateOverride;
    std::uint16_t worst = 0;
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      const std::uint8_t bit = static_cast<std::uint8_t>(1u << i);
      if ((status_.rejected & bit) != 0) {
        ++row_rejections_[i];
      } else if ((mask & bit) != 0) {
        row_rejections_[i] = 0;
      }
      if (row_rejections_[i] > worst) worst = row_rejections_[i];
    }
    status_.consecutive_rejections = worst;
    return g;
  }

  // Post-step checks (P is symmetric already: the EKF computes one triangle, the UKF
  // symmetrises after predict and update): P ceilings, positive definiteness (verified by Cholesky
  // every step; rounding, mostly in float during long predict-only stretches where Vx and the
  // forces become almost perfectly correlated, can lose it), finiteness. A P that fails gets a
  // relative diagonal jitter (kCovarianceRepaired); a non-finite or unrepairable one resets the
  // filter. A successful factorisation also proves P finite (every entry of its lower triangle
  // enters a pivot, and a non-finite pivot fails), so P's own finiteness test runs only when
  // the factorisation fails. The factor is left in L (lower triangle) for a filter that draws
  // sigma points from P next step; posterior_factored_ says whether it is still P's.
  void finishStep(const Measurement& y, StateMatrix& L) {
    if (clampDiagonal<T, N>(P_, nullptr, p_ceiling_)) status_.faults |= kCovarianceClamped;
    const bool finite = stateFinite();
    posterior_factored_ = finite && choleskyLower(P_, L);
    if (!posterior_factored_ && !(finite && allFinite() && repairCovariance())) resetAfterFault(y);
    if (status_.fused == 0) status_.faults |= kPredictOnly;
    ++status_.steps_since_reset;
  }

  // P += eps diag(P), eps from 1e-6 up to 1e-2, until its Cholesky factorisation succeeds.
  bool repairCovariance() {
    StateMatrix L;
    status_.faults |= kCovarianceRepaired;
    const StateVector d = P_.diagonal();
    for (T eps = T(1e-6); eps <= T(1e-2); eps *= T(10)) {
      P_.diagonal() += eps * d;
      if (cholesky(P_, L)) return true;
    }
    return false;
  }

  // x finite, and x and P (one triangle) finite: v * 0 is 0 for a finite v and NaN otherwise,
  // so one test of the sum replaces 20 (a sum of the values themselves could overflow).
  bool stateFinite() const {
    T s = T(0);
    VSE_UNROLL for (int j = 0; j < N; ++j) s += x_(j) * T(0);
    return s == T(0);
  }
  bool allFinite() const {
    T s = T(0);
    VSE_UNROLL for (int j = 0; j < N; ++j) {
      s += x_(j) * T(0);
      VSE_UNROLL for (int i = 0; i <= j; ++i) s += P_(i, j) * T(0);
    }
    return s == T(0);
  }

  // Resets after a non-finite state or an unrepairable P. kStateNonFinite says which of the two.
  void resetAfterFault(const Measurement& y) {
    const bool non_finite = !allFinite();
    StateVector x0 = x0_;
    if ((status_.available & 1u) != 0) x0(0) = y.value(0) / scale(0);
    restart(x0);
    ++status_.reset_count;
    status_.steps_since_reset = 0;
    status_.faults |= kReset | (non_finite ? std::uint32_t{kStateNonFinite} : std::uint32_t{0});
  }

  std::uint32_t adapt(const InnovationRecord<T, N, M>& record) {
    if (status_.steps_since_reset < adaptation_start_) return 0;
    const std::uint32_t f = adaptation_.adapt(record, Q_, R_, limits_);
    status_.faults |= f;
    return f;
  }

  Model model_;
  Adaptation adaptation_{};
  StateVector x_;
  StateMatrix P_, Q_;
  MeasurementMatrix R_;
  StateVector x0_;
  StateMatrix P0_, Q0_;
  MeasurementMatrix R0_;
  T dt_ = T(0.01);
  NoiseLimits<T, N, M> limits_{};
  T p_ceiling_[N] = {};
  T gate_chi2_[M] = {};
  bool gate_enabled_ = true;
  int max_rejections_ = 50;
  std::uint16_t row_rejections_[M] = {};  // consecutive gate rejections of each row
  std::uint32_t adaptation_start_ = 0;
  Input last_input_ = Input::Zero();
  T input_sd_[U] = {};  // FilterConfig::input_noise
  bool input_noise_ = false;
  T stiffness_sd_ = T(0);          // FilterConfig::stiffness_uncertainty
  T stiffness_step_scale_ = T(1);  // sqrt(q_period / dt): the process term's per-step scale
  T inv_lowest_friction_ = T(0);   // 1 / FilterConfig::lowest_friction, 0 if off
  bool counts_stiffness_ = false;  // either of the two above is on
  struct StiffnessSd {
    T front, rear;
  };
  StiffnessSd step_stiffness_sd_ = {};  // this step's, from the predict for the update
  Context contexts_[2] = {};            // this step's and the previous step's (beginStep)
  std::uint8_t current_context_ = 0;
  bool input_held_ = false;  // contexts_ holds a previous step's input
  // finishStep left the Cholesky factor of P in its L, and P has not changed since: only
  // restart() writes P outside a step.
  bool posterior_factored_ = false;
  model::LateralMode mode_ = model::LateralMode::kDynamic;
  Status status_{};

 private:
  // Masked innovation covariance (rows outside `mask` become identity rows), its Cholesky
  // factor and the NIS. False (and kFactorisationFailed) if it is not positive definite.
  bool factorise(const MeasurementVector& e_full, const MeasurementMatrix& S_full,
                 std::uint8_t mask, GateResult& g) {
    if (mask == kAllRows<M>) {  // the usual case
      g.e = e_full;
      g.S = S_full;
    } else {
      for (int i = 0; i < M; ++i) {
        const bool ri = ((mask >> i) & 1u) != 0;
        g.e(i) = ri ? e_full(i) : T(0);
        for (int j = 0; j < M; ++j) {
          const bool rj = ((mask >> j) & 1u) != 0;
          g.S(i, j) = (ri && rj) ? S_full(i, j) : (i == j ? T(1) : T(0));
        }
      }
    }
    if (!cholesky(g.S, g.L)) {
      status_.faults |= kFactorisationFailed;
      g.mask = 0;
      return false;
    }
    MeasurementVector w = g.e;
    forwardSubstitute(g.L, w);
    status_.nis = w.squaredNorm();
    status_.nis_dof = static_cast<std::uint8_t>(popcount(mask));
    return true;
  }
};

}  // namespace vse::estimator
