// vse-eval's floor for the matched truth: an EKF of the estimator's own model that is told the
// truth's axle forces at every step, and knows the simulation's noise (the configuration's Q of
// Vx, Vy and r, its input-noise term and R; vse-eval passes the noise-exact ones). The forces
// are states every real filter must estimate, from the speed and ay alone; this one is given
// them, so it knows more than any estimator of this model can, and its error is a floor under
// theirs. A reference for docs/results.md only, never for firmware: it reads the truth.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "run_estimator.hpp"
#include "sensor_log.hpp"
#include "vse/estimator/config.hpp"
#include "vse/model/single_track_model.hpp"

namespace vse::tools {

struct ForcesKnownRun {
  std::vector<double> beta, r;  // rad, rad/s, one per log row
};

// The same order as FilterCore::step: the prediction holds the previous row's input (eq 26),
// the update takes this row's (eq 28), Joseph form. Rows without all three measurements are
// predicted only.
inline ForcesKnownRun runForcesKnownEkf(const SensorLog& log, const TruthStates& truth,
                                        const estimator::FilterConfig& c) {
  using Model = model::SingleTrackModel<double>;
  const Model model(c.vehicle, c.model);
  Model::State x;
  Model::StateMatrix P = Model::StateMatrix::Zero();
  Model::StateMatrix Q = Model::StateMatrix::Zero();
  for (int i = 0; i < 5; ++i) {
    const auto k = static_cast<std::size_t>(i);
    x(i) = c.x0[k];
    P(i, i) = c.p0[k];
    Q(i, i) = c.q0[k] * estimator::qPerStep(c);
  }
  const std::array<double, 3> r0 = estimator::effectiveR0(c);
  const Eigen::Matrix3d R = Eigen::Vector3d(r0[0], r0[1], r0[2]).asDiagonal();
  const Eigen::Vector2d input_variance(c.input_noise[0] * c.input_noise[0],
                                       c.input_noise[1] * c.input_noise[1]);
  // The forces are the truth's, known exactly: no variance, no correlation.
  auto tell = [&](const std::array<double, 5>& xt) {
    x(Model::kFxf) = xt[Model::kFxf];
    x(Model::kFxr) = xt[Model::kFxr];
    for (int i : {Model::kFxf, Model::kFxr}) {
      P.row(i).setZero();
      P.col(i).setZero();
    }
  };
  ForcesKnownRun out;
  model::LateralMode mode = model::LateralMode::kDynamic;
  Model::Context held{};
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    const SensorRow& row = log.rows[k];
    const Model::Context ctx = model.context(Model::Input(row.delta, row.ax), x(Model::kVx), mode);
    mode = ctx.mode;
    const Model::Context& predict = k == 0 ? ctx : held;
    tell(truth[k == 0 ? 0 : k - 1]);
    const Model::StateMatrix F = model.transitionJacobian(predict, x, c.dt);
    const Model::InputMatrix G = model.inputJacobian(predict, x, c.dt);
    x = model.transition(predict, x, c.dt);
    P = F * P * F.transpose() + Q + G * input_variance.asDiagonal() * G.transpose();
    held = ctx;
    tell(truth[k]);
    if (row.present == 0b111u) {
      const Model::MeasurementMatrix H = model.measurementJacobian(ctx, x);
      const Eigen::Vector3d innovation =
          Eigen::Vector3d(row.meas[0], row.meas[1], row.meas[2]) - model.measure(ctx, x);
      const Eigen::Matrix3d S = H * P * H.transpose() + R;
      const Eigen::Matrix<double, 5, 3> K = P * H.transpose() * S.inverse();
      x += K * innovation;
      const Model::StateMatrix I_KH = Model::StateMatrix::Identity() - K * H;
      P = I_KH * P * I_KH.transpose() + K * R * K.transpose();
    }
    out.beta.push_back(std::atan2(x(Model::kVy), std::abs(x(Model::kVx))));
    out.r.push_back(x(Model::kYawRate));
  }
  return out;
}

}  // namespace vse::tools
