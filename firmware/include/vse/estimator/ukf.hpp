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
// (below); sample covariances and the update compute one triangle, so P stays exactly symmetric,
// and a P that fails its Cholesky factorisation gets a relative diagonal jitter
// (kCovarianceRepaired) or, failing that, a reset.
#pragma once

#include <cmath>

#include "vse/estimator/filter_core.hpp"
#include "vse/estimator/structured.hpp"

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

  // The sigma points x +- gamma L(:, c) (eq 33, 37). L is lower triangular: column c has no
  // entries above row c.
  [[gnu::always_inline]] void sigmaPair(const StateMatrix& L, int c, StateVector& plus,
                                        StateVector& minus) const {
    plus = this->x_;
    minus = this->x_;
    VSE_UNROLL for (int r = c; r < N; ++r) {
      const T s = gamma_ * L(r, c);
      plus(r) += s;
      minus(r) -= s;
    }
  }

  // The weighted mean of the points' images v (eq 39, 42), as the central image plus
  // wi sum_i (v_i - v_0), and the deviations sampleCovariance takes: d[0] = mean - v_0,
  // d[i] = v_i - mean.
  template <int K>
  [[gnu::always_inline]] Eigen::Matrix<T, K, 1> meanAndDeviations(
      const Eigen::Matrix<T, K, 1> (&v)[kSigmaPoints], T (&d)[kSigmaPoints][K]) const {
    Eigen::Matrix<T, K, 1> dev = Eigen::Matrix<T, K, 1>::Zero();
    for (int i = 1; i < kSigmaPoints; ++i) dev += v[i] - v[0];
    dev *= wi_;
    const Eigen::Matrix<T, K, 1> mean = v[0] + dev;
    VSE_UNROLL for (int k = 0; k < K; ++k) d[0][k] = dev(k);
    for (int i = 1; i < kSigmaPoints; ++i) {
      VSE_UNROLL for (int k = 0; k < K; ++k) d[i][k] = v[i](k) - mean(k);
    }
    return mean;
  }

  // One triangle of wc0 d0 d0' + wi sum_i di di' + A (eq 40, 43), mirrored: exactly symmetric.
  // d[0] is the mean's deviation from the central point, d[i] point i's from the mean.
  template <int K>
  [[gnu::always_inline]] void sampleCovariance(const T (&d)[kSigmaPoints][K],
                                               const Eigen::Matrix<T, K, K>& A,
                                               Eigen::Matrix<T, K, K>& out) const {
    VSE_UNROLL for (int c = 0; c < K; ++c) {
      VSE_UNROLL for (int r = 0; r <= c; ++r) {
        T s = T(0);
        for (int i = 1; i < kSigmaPoints; ++i) s += d[i][r] * d[i][c];
        out(r, c) = wc0_ * d[0][r] * d[0][c] + wi_ * s + A(r, c);
      }
    }
    mirrorUpper(out);
  }

  // Cholesky factor of P (lower triangle only: the upper one is never read); if rounding cost P its
  // definiteness, the core's relative jitter repairs it (kCovarianceRepaired); failing that the
  // filter resets (the step ends there).
  bool factorCovariance(StateMatrix& L, const Measurement& y) {
    if (choleskyLower(this->P_, L)) return true;
    if (this->repairCovariance() && choleskyLower(this->P_, L)) return true;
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
  StateMatrix posterior_factor_ = StateMatrix::Zero();  // finishStep's, see posterior_factored_
};

// Defined outside the class so that techniques.hpp can declare the study's instances extern:
// consumers then link vse_estimator instead of compiling each filter again.
template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
auto Ukf<T, ModelT, AdaptT>::step(const Input& u, const Measurement& y) -> const Status& {
  const auto ctx = this->beginStep(u);

  // Sigma points of the posterior, propagated through f (eq 38), from the factor the previous
  // step's health check left (the same bits as factoring P again), unless P has changed since.
  StateMatrix& L = posterior_factor_;
  if (!this->posterior_factored_ && !factorCovariance(L, y)) return this->status_;
  StateVector chi[kSigmaPoints];
  StateVector plus, minus;
  const StateVector prior = this->x_;
  chi[0] = propagate(ctx.predict, this->x_);
  VSE_UNROLL for (int c = 0; c < N; ++c) {
    sigmaPair(L, c, plus, minus);
    chi[1 + c] = propagate(ctx.predict, plus);
    chi[1 + N + c] = propagate(ctx.predict, minus);
  }
  // Eq 39-40, as deviations from the central point; P- = sample covariance + Q, plus the input
  // sensors' noise and the tire stiffnesses' uncertainty to first order about the prior mean (the
  // EKF's terms: neither is a sigma-point dimension).
  T d[kSigmaPoints][N];
  this->x_ = meanAndDeviations(chi, d);
  sampleCovariance(d, this->Q_, this->P_);
  const StateVector prior_si = this->toSI(prior);
  this->addInputNoise(ctx.predict, prior_si);
  this->addStiffnessNoise(ctx.predict, prior_si);

  const std::uint8_t available = this->availableMask(y);
  if (available != 0) {
    // Redraw around the prediction, so the update sees Q; through h (eq 41).
    if (!factorCovariance(L, y)) return this->status_;
    MeasurementVector gam[kSigmaPoints];
    const StateVector predicted_si = this->toSI(this->x_);
    gam[0] = this->model_.measure(ctx.update, predicted_si);
    VSE_UNROLL for (int c = 0; c < N; ++c) {
      sigmaPair(L, c, plus, minus);
      gam[1 + c] = this->model_.measure(ctx.update, this->toSI(plus));
      gam[1 + N + c] = this->model_.measure(ctx.update, this->toSI(minus));
    }
    // Eq 42-44, as deviations. The state deviations of the redrawn points are +-gamma L(:, c),
    // so Pxy = wi gamma sum_c L(:, c) (dy(+c) - dy(-c))'; it is kept transposed (M x N), in the
    // place the EKF's H P takes (K = Pxy S^-1 = (S^-1 Pxy')').
    T dy[kSigmaPoints][M];
    const MeasurementVector y_pred = meanAndDeviations(gam, dy);
    MeasurementMatrix S;  // exactly symmetric, as the EKF's: the noise adaptation relies on it
    sampleCovariance(dy, this->R_, S);
    this->addStiffnessMeasurementNoise(ctx.update, predicted_si, S);
    Eigen::Matrix<T, M, N> PxyT;
    const T w = wi_ * gamma_;
    VSE_UNROLL for (int m = 0; m < M; ++m) {
      VSE_UNROLL for (int r = 0; r < N; ++r) {
        T s = T(0);
        VSE_UNROLL for (int c = 0; c <= r; ++c) s += L(r, c) * (dy[1 + c][m] - dy[1 + N + c][m]);
        PxyT(m, r) = w * s;
      }
    }
    const MeasurementVector e = y.value - y_pred;
    const GateResult g = this->gate(e, S, available);
    if (g.mask != 0) {
      for (int m = 0; m < M; ++m) {
        if (((g.mask >> m) & 1u) == 0) PxyT.row(m).setZero();
      }
      GainMatrix K;  // eq 45
      choleskySolveTransposed(g.L, PxyT, K);
      this->x_ += K * g.e;  // eq 46
      // Eq 47 with its sign corrected, P = P- - K S K', in Joseph form: with the statistical
      // linearisation H = Pxy' P-^-1, (I - K H) P- (I - K H)' + K (S - H P- H') K' expands to
      // P- - K Pxy' - Pxy K' + K S K', which is the EKF's expanded Joseph form with H P- = Pxy'
      // (structured.hpp; it keeps the first-order insensitivity to an error in K).
      josephUpdate(this->P_, K, PxyT, g.S);
      adaptAfterUpdate(g, K, L);
    }
  }
  this->finishStep(y, L);
  return this->status_;
}

}  // namespace vse::estimator
