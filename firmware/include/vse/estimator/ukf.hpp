// Unscented Kalman filter (eq 31-47) over a static model policy, with a noise-adaptation policy:
//   Ukf<double, SingleTrackModel, FixedNoise>          fixed Q/R baseline
//   Ukf<double, SingleTrackModel, CovarianceMatching>  technique III (CM-RAUKF, eq 58-61)
//   Ukf<double, SingleTrackModel, MaximumLikelihood>   technique IV  (MLP-RAUKF, eq 65-67)
//
// Sigma points are redrawn from P- after Q is added (NOTES section 6: a filter that propagates
// the first set through h ignores Q in its update). Means and covariances are accumulated as
// deviations from the central point, which is algebraically the same as eq 39-44 but does not
// lose digits to the huge cancelling weights of small alpha (the paper's alpha = 0.005 gives
// W0m of about -4e4). The covariance update is eq 47 with the sign corrected, in Joseph form
// (josephUpdate); P is symmetrised after predict and update, and a P that fails its Cholesky
// factorisation gets a relative diagonal jitter (kCovarianceRepaired) or, failing that, a reset.
#pragma once

#include <cmath>

#include "vse/estimator/filter_core.hpp"

namespace vse::estimator {

template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
class Ukf : public FilterCore<T, ModelT, AdaptT> {
  using Core = FilterCore<T, ModelT, AdaptT>;

 public:
  using typename Core::GainMatrix;
  using typename Core::GateResult;
  using typename Core::Input;
  using typename Core::Measurement;
  using typename Core::MeasurementJacobian;
  using typename Core::MeasurementMatrix;
  using typename Core::MeasurementVector;
  using typename Core::Model;
  using typename Core::StateMatrix;
  using typename Core::StateVector;
  using typename Core::Status;
  static constexpr int N = Core::N;
  static constexpr int M = Core::M;
  static constexpr int kSigmaPoints = 2 * N + 1;

  explicit Ukf(const FilterConfig& config = defaultConfig())
      : Core(Model(config.vehicle, config.model), config) {
    configureWeights(config.unscented);
  }
  Ukf(const Model& model, const FilterConfig& config) : Core(model, config) {
    configureWeights(config.unscented);
  }

  void configure(const FilterConfig& config) {
    Core::configure(config);
    configureWeights(config.unscented);
  }

  T weightMean0() const { return wm0_; }
  T weightCovariance0() const { return wc0_; }
  T weight() const { return wi_; }

  const Status& step(const Input& u, const Measurement& y);

 private:
  StateVector propagate(const typename Model::Context& ctx, const StateVector& z) const {
    return this->fromSI(this->model_.transition(ctx, this->toSI(z), this->dt_));
  }

  // Eq 47 with its sign corrected, P = P- - K S K', evaluated in Joseph form so that rounding
  // cannot make it indefinite (float lost definiteness here near standstill, where Vx and the
  // forces are almost perfectly correlated): with the statistical linearisation
  // H = Pxy' P-^-1 and R_eff = S - H P- H' (R plus the measurement spread that H does not
  // explain), (I - K H) P- (I - K H)' + K R_eff K' equals P- - K S K' exactly in exact
  // arithmetic and is a sum of positive semidefinite terms.
  void josephUpdate(const GainMatrix& K, const GainMatrix& Pxy, const GateResult& g,
                    const StateMatrix& L_prior) {
    GainMatrix Ht = Pxy;  // P-^-1 Pxy = H'
    choleskySolve(L_prior, Ht);
    const Eigen::Matrix<T, M, N> H = Ht.transpose();
    MeasurementMatrix R_eff = g.S - H * this->P_ * Ht;
    detail::maskSymmetric(R_eff, g.mask);
    symmetrize(R_eff);
    StateMatrix IKH = -K * H;
    IKH.diagonal().array() += T(1);
    this->P_ = IKH * this->P_ * IKH.transpose() + K * R_eff * K.transpose();
  }

  // Cholesky factor of P; if rounding cost P its definiteness, the core's relative jitter
  // repairs it (kCovarianceRepaired); failing that the filter resets (the step ends there).
  bool factorCovariance(StateMatrix& L, const Measurement& y) {
    if (cholesky(this->P_, L)) return true;
    if (this->repairCovariance() && cholesky(this->P_, L)) return true;
    this->resetAfterFault(y);
    this->status_.faults |= kPredictOnly;
    return false;
  }

  // CM: Kq = K, Kr = I (eq 58-61 reduce to the EKF form, noise_adaptation.hpp).
  // MLP: the EM gains Gq = Q P-^-1 K and Gr = R S^-1 (eq 65-67, one EM iteration a step).
  void adaptAfterUpdate(const GateResult& g, const GainMatrix& K, const StateMatrix& L_prior) {
    if constexpr (Core::Adaptation::kKind == AdaptationKind::kCovarianceMatching) {
      this->adapt({g.e, g.S, K, nullptr, g.mask});
    } else if constexpr (Core::Adaptation::kKind == AdaptationKind::kMaximumLikelihood) {
      GainMatrix X = K;  // P-^-1 K
      choleskySolve(L_prior, X);
      const GainMatrix Gq = this->Q_ * X;
      MeasurementMatrix Rm = this->R_;
      detail::maskSymmetric(Rm, g.mask);
      MeasurementMatrix Y = Rm;  // S^-1 Rm, so Gr = Y' = Rm S^-1
      choleskySolve(g.L, Y);
      const MeasurementMatrix Gr = Y.transpose();
      this->adapt({g.e, g.S, Gq, &Gr, g.mask});
    }
  }

  void configureWeights(const UnscentedConfig& u) {
    const double n = N;
    const double lambda = u.alpha * u.alpha * (n + u.kappa) - n;
    wm0_ = T(lambda / (n + lambda));
    wc0_ = T(lambda / (n + lambda) + 1.0 - u.alpha * u.alpha + u.beta);
    wi_ = T(1.0 / (2.0 * (n + lambda)));
    gamma_ = T(std::sqrt(n + lambda));
  }

  T wm0_ = T(0), wc0_ = T(2), wi_ = T(0.1), gamma_ = T(2.2360679774997896964);
};

// Defined outside the class so that techniques.hpp can declare the study's instances extern:
// consumers then link vse_estimator_instances instead of compiling each filter again.
template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
auto Ukf<T, ModelT, AdaptT>::step(const Input& u, const Measurement& y) -> const Status& {
  const auto ctx = this->beginStep(u);

  // Sigma points of the posterior (eq 33, 37), propagated through f (eq 38).
  StateMatrix L;
  if (!factorCovariance(L, y)) return this->status_;
  StateVector chi[kSigmaPoints];
  chi[0] = propagate(ctx, this->x_);
  for (int i = 0; i < N; ++i) {
    chi[1 + i] = propagate(ctx, this->x_ + gamma_ * L.col(i));
    chi[1 + N + i] = propagate(ctx, this->x_ - gamma_ * L.col(i));
  }
  // Eq 39-40.
  StateVector mean_dev = StateVector::Zero();
  for (int i = 1; i < kSigmaPoints; ++i) mean_dev += wi_ * (chi[i] - chi[0]);
  const StateVector x_pred = chi[0] + mean_dev;
  StateMatrix P = wc0_ * mean_dev * mean_dev.transpose();
  for (int i = 1; i < kSigmaPoints; ++i) {
    const StateVector d = chi[i] - x_pred;
    P += wi_ * d * d.transpose();
  }
  this->x_ = x_pred;
  this->P_ = P + this->Q_;
  symmetrize(this->P_);

  const std::uint8_t available = this->availableMask(y);
  if (available != 0) {
    // Redraw around the prediction, so the update sees Q; through h (eq 41).
    if (!factorCovariance(L, y)) return this->status_;
    StateVector sigma[kSigmaPoints];
    MeasurementVector gam[kSigmaPoints];
    sigma[0] = this->x_;
    for (int i = 0; i < N; ++i) {
      sigma[1 + i] = this->x_ + gamma_ * L.col(i);
      sigma[1 + N + i] = this->x_ - gamma_ * L.col(i);
    }
    for (int i = 0; i < kSigmaPoints; ++i) {
      gam[i] = this->model_.measure(ctx, this->toSI(sigma[i]));
    }
    // Eq 42-44.
    MeasurementVector y_dev = MeasurementVector::Zero();
    for (int i = 1; i < kSigmaPoints; ++i) y_dev += wi_ * (gam[i] - gam[0]);
    const MeasurementVector y_pred = gam[0] + y_dev;
    MeasurementMatrix S = wc0_ * y_dev * y_dev.transpose() + this->R_;
    GainMatrix Pxy = GainMatrix::Zero();  // the central point adds nothing: sigma[0] = x-
    for (int i = 1; i < kSigmaPoints; ++i) {
      const MeasurementVector dy = gam[i] - y_pred;
      S += wi_ * dy * dy.transpose();
      Pxy += wi_ * (sigma[i] - this->x_) * dy.transpose();
    }
    symmetrize(S);  // exactly symmetric, as the EKF's: the noise adaptation relies on it
    const MeasurementVector e = y.value - y_pred;
    const GateResult g = this->gate(e, S, available);
    if (g.mask != 0) {
      for (int i = 0; i < M; ++i) {
        if (((g.mask >> i) & 1u) == 0) Pxy.col(i).setZero();
      }
      // Eq 45: K = Pxy S^-1, as K' = S^-1 Pxy'.
      Eigen::Matrix<T, M, N> Kt = Pxy.transpose();
      choleskySolve(g.L, Kt);
      const GainMatrix K = Kt.transpose();
      this->x_ += K * g.e;  // eq 46
      josephUpdate(K, Pxy, g, L);
      symmetrize(this->P_);
      adaptAfterUpdate(g, K, L);
    }
  }
  this->finishStep(y);
  return this->status_;
}

}  // namespace vse::estimator
