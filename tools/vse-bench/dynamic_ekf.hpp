// The benchmark's baseline: the fixed-noise EKF of this model written plainly with dynamic-size
// Eigen matrices (MatrixXd), as a first implementation would be: same model, same Joseph-form
// update, no structure exploited. Only for the ratio in docs/benchmarks.md, never for firmware.
#pragma once

#include <Eigen/Dense>

#include "vse/estimator/config.hpp"
#include "vse/model/single_track_model.hpp"

namespace vse::bench {

class DynamicEkf {
 public:
  explicit DynamicEkf(const estimator::FilterConfig& c)
      : model_(c.vehicle, c.model), dt_(c.dt), x_(5), P_(5, 5), Q_(5, 5), R_(3, 3) {
    P_.setZero();
    Q_.setZero();
    R_.setZero();
    for (int i = 0; i < 5; ++i) {
      x_(i) = c.x0[static_cast<std::size_t>(i)];
      P_(i, i) = c.p0[static_cast<std::size_t>(i)];
      Q_(i, i) = c.q0[static_cast<std::size_t>(i)] * estimator::qPerStep(c);
    }
    for (int i = 0; i < 3; ++i) R_(i, i) = c.r0[static_cast<std::size_t>(i)];
  }

  void step(double delta, double ax, const Eigen::VectorXd& y) {
    using Model = model::SingleTrackModel<double>;
    const Model::Input u(delta, ax);
    const auto ctx = model_.context(u, x_(0), mode_);
    mode_ = ctx.mode;
    const auto& predict = held_ ? held_ctx_ : ctx;  // eq 26: the previous input held
    const Model::State xs = x_;
    const Eigen::MatrixXd F = model_.transitionJacobian(predict, xs, dt_);
    x_ = model_.transition(predict, xs, dt_);
    held_ctx_ = ctx;
    held_ = true;
    P_ = F * P_ * F.transpose() + Q_;
    const Model::State xp = x_;
    const Eigen::MatrixXd H = model_.measurementJacobian(ctx, xp);
    const Eigen::VectorXd e = y - Eigen::VectorXd(model_.measure(ctx, xp));
    const Eigen::MatrixXd S = H * P_ * H.transpose() + R_;
    const Eigen::MatrixXd K = P_ * H.transpose() * S.inverse();
    x_ += K * e;
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(5, 5) - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * R_ * K.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
  }
  const Eigen::VectorXd& state() const { return x_; }

 private:
  model::SingleTrackModel<double> model_;
  double dt_;
  model::LateralMode mode_ = model::LateralMode::kDynamic;
  model::SingleTrackModel<double>::Context held_ctx_{};
  bool held_ = false;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_, Q_, R_;
};

}  // namespace vse::bench
