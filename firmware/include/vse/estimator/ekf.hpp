// Extended Kalman filter (eq 21-25) over a static model policy, with a noise-adaptation policy:
//   Ekf<double, SingleTrackModel, FixedNoise>          fixed Q/R baseline
//   Ekf<double, SingleTrackModel, CovarianceMatching>  technique I  (CM-RAEKF)
//   Ekf<double, SingleTrackModel, MaximumLikelihood>   technique II (MLP-RAEKF)
// The covariance update is the Joseph form; predict and update compute one triangle of P and
// mirror it (vse/estimator/structured.hpp), so P stays exactly symmetric.
#pragma once

#include "vse/estimator/filter_core.hpp"
#include "vse/estimator/structured.hpp"

namespace vse::estimator {

template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
class Ekf : public FilterCore<T, ModelT, AdaptT> {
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

  explicit Ekf(const FilterConfig& config = defaultConfig())
      : Core(Model(config.vehicle, config.model), config) {}
  Ekf(const Model& model, const FilterConfig& config) : Core(model, config) {}

  // One step: predict over dt with the previous step's input held (eq 26), then update with the
  // measurements present in y, sampled with input u (eq 28).
  const Status& step(const Input& u, const Measurement& y);
};

// Defined outside the class so that techniques.hpp can declare the study's instances extern:
// consumers then link vse_estimator instead of compiling each filter again.
template <typename T, template <typename> class ModelT, template <typename, int, int> class AdaptT>
auto Ekf<T, ModelT, AdaptT>::step(const Input& u, const Measurement& y) -> const Status& {
  const auto ctx = this->beginStep(u);

  // Predict, eq 21-22, plus the input sensors' noise and the tire stiffnesses' uncertainty. F at
  // the previous estimate, with its structural zeros skipped.
  const StateVector x_si = this->toSI(this->x_);
  StateMatrix F = this->model_.transitionJacobian(ctx.predict, x_si, this->dt_);
  this->scaleTransitionJacobian(F);
  const StateVector x_pred_si = this->model_.transition(ctx.predict, x_si, this->dt_);
  this->x_ = this->fromSI(x_pred_si);
  propagateCovariance<Model>(F, this->P_, this->Q_);
  this->addInputNoise(ctx.predict, x_si);
  this->addStiffnessNoise(ctx.predict, x_si);

  // Update, eq 23-25, with the rows that are available and pass the gate.
  const std::uint8_t available = this->availableMask(y);
  if (available != 0) {
    MeasurementJacobian H = this->model_.measurementJacobian(ctx.update, x_pred_si);
    this->scaleMeasurementJacobian(H);
    const MeasurementVector e = y.value - this->model_.measure(ctx.update, x_pred_si);
    Eigen::Matrix<T, M, N> HP;
    multiplyHP<Model>(H, this->P_, HP);
    MeasurementMatrix S;
    innovationCovariance<Model>(HP, H, this->R_, S);
    this->addStiffnessMeasurementNoise(ctx.update, x_pred_si, S);
    const GateResult g = this->gate(e, S, available);
    if (g.mask != 0) {
      for (int i = 0; i < M; ++i) {
        if (((g.mask >> i) & 1u) == 0) HP.row(i).setZero();
      }
      // K = (S^-1 H P)' (eq 23, P symmetric), by the Cholesky factor of S.
      GainMatrix K;
      choleskySolveTransposed(g.L, HP, K);
      this->x_ += K * g.e;                 // eq 24
      josephUpdate(this->P_, K, HP, g.S);  // eq 25
      if constexpr (Core::Adaptation::kKind != AdaptationKind::kFixed) {
        this->adapt({g.e, g.S, K, nullptr, g.mask});
      }
    }
  }
  StateMatrix L;  // the posterior's factor: the EKF does not need it
  this->finishStep(y, L);
  return this->status_;
}

}  // namespace vse::estimator
