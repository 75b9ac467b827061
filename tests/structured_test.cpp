// The EKF's structured covariance algebra (vse/estimator/structured.hpp) against the dense
// formulas it replaces, on random matrices with the model's structure; and the model's
// declared structure (unit rows of F and H) against its Jacobians.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "test_support.hpp"
#include "vse/estimator/structured.hpp"
#include "vse/model/single_track_model.hpp"

namespace {

using vse::test::Mat3;
using vse::test::Mat5;
using Mat35 = Eigen::Matrix<double, 3, 5>;
using Mat53 = Eigen::Matrix<double, 5, 3>;

Mat5 randomSpd(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat5 A;
  for (int i = 0; i < 25; ++i) A(i) = n(rng);
  return A * A.transpose() + 0.1 * Mat5::Identity();
}

constexpr int kUnit[3] = {0, 2, -1};

TEST(StructuredAlgebra, PropagateEqualsDenseFPFtPlusQ) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Mat5 F = Mat5::Identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 5; ++j) F(i, j) += 0.1 * n(rng);
    }
    const Mat5 P = randomSpd(rng);
    const Mat5 Q = randomSpd(rng);
    Mat5 out = P;
    vse::estimator::propagateCovariance<3>(F, out, Q);
    const Mat5 dense = F * P * F.transpose() + Q;
    EXPECT_LT((out - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
    EXPECT_EQ((out - out.transpose()).cwiseAbs().maxCoeff(), 0.0) << "exactly symmetric";
  }
}

TEST(StructuredAlgebra, InnovationCovarianceAndJosephEqualTheDenseForms) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Mat35 H = Mat35::Zero();
    H(0, 0) = 1.0;
    H(1, 2) = 1.0;
    for (int j = 0; j < 5; ++j) H(2, j) = n(rng);
    const Mat5 P = randomSpd(rng);
    const Mat3 R = Eigen::Vector3d(0.1, 0.01, 0.5).asDiagonal();
    Mat35 HP;
    vse::estimator::multiplyHP(H, kUnit, P, HP);
    EXPECT_LT((HP - H * P).cwiseAbs().maxCoeff(), 1e-12);
    Mat3 S;
    vse::estimator::innovationCovariance(HP, H, kUnit, R, S);
    const Mat3 S_dense = H * P * H.transpose() + R;
    EXPECT_LT((S - S_dense).cwiseAbs().maxCoeff(), 1e-12 * S_dense.cwiseAbs().maxCoeff());

    // The optimal gain and a perturbed one (the Joseph form holds for any K).
    for (const double perturbation : {0.0, 0.05}) {
      Mat53 K = P * H.transpose() * S_dense.inverse();
      for (int i = 0; i < 15; ++i) K(i) += perturbation * n(rng);
      Mat5 out = P;
      vse::estimator::josephUpdate(out, K, HP, S);
      const Mat5 IKH = Mat5::Identity() - K * H;
      const Mat5 dense = IKH * P * IKH.transpose() + K * R * K.transpose();
      EXPECT_LT((out - dense).cwiseAbs().maxCoeff(), 1e-11 * dense.cwiseAbs().maxCoeff())
          << "perturbation " << perturbation;
      EXPECT_EQ((out - out.transpose()).cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

TEST(ModelStructure, RandomWalkRowsOfFAndUnitRowsOfHAreWhatTheModelDeclares) {
  using Model = vse::model::SingleTrackModel<double>;
  const Model model(vse::model::paperVehicle(), vse::model::ModelOptions{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double vx : {-3.0, 0.5, 2.0, 30.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      Model::State x;
      x << vx, u(rng), 0.5 * u(rng), 3000 * u(rng), 3000 * u(rng);
      const Model::Input in(0.5 * u(rng), 5 * u(rng));
      const auto ctx = model.context(in, vx, vse::model::LateralMode::kDynamic);
      const Mat5 F = model.transitionJacobian(ctx, x, 0.01);
      for (int i = Model::kRandomWalkStart; i < Model::kStates; ++i) {
        for (int j = 0; j < Model::kStates; ++j) EXPECT_EQ(F(i, j), i == j ? 1.0 : 0.0);
      }
      const Mat35 H = model.measurementJacobian(ctx, x);
      for (int m = 0; m < Model::kMeasurements; ++m) {
        const int k = Model::kUnitMeasurement[m];
        if (k < 0) continue;
        for (int j = 0; j < Model::kStates; ++j) EXPECT_EQ(H(m, j), j == k ? 1.0 : 0.0);
      }
    }
  }
}

}  // namespace
