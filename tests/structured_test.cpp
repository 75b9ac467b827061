// The EKF's structured covariance algebra (vse/estimator/structured.hpp) against the dense
// formulas it replaces, on random matrices with the model's structure; and the model's
// declared structure (unit rows and structural zeros of F and H) against its Jacobians.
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

using Model = vse::model::SingleTrackModel<double>;

// Two random-walk rows and otherwise dense rows of F: the products' generic case.
struct DenseRowsStructure {
  static constexpr int kRandomWalkStart = 3;
  static constexpr std::uint8_t kTransitionColumns[5] = {0x1f, 0x1f, 0x1f, 1u << 3, 1u << 4};
};

template <typename Structure>
void expectPropagateEqualsDense(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Mat5 F = Mat5::Identity();
    for (int i = 0; i < Structure::kRandomWalkStart; ++i) {
      for (int j = 0; j < 5; ++j) {
        if (((Structure::kTransitionColumns[i] >> j) & 1u) != 0) F(i, j) += 0.1 * n(rng);
      }
    }
    const Mat5 P = randomSpd(rng);
    const Mat5 Q = randomSpd(rng);
    Mat5 out = P;
    vse::estimator::propagateCovariance<Structure>(F, out, Q);
    const Mat5 dense = F * P * F.transpose() + Q;
    EXPECT_LT((out - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
    EXPECT_EQ((out - out.transpose()).cwiseAbs().maxCoeff(), 0.0) << "exactly symmetric";
  }
}

TEST(StructuredAlgebra, PropagateEqualsDenseFPFtPlusQ) {
  expectPropagateEqualsDense<DenseRowsStructure>(7);
  expectPropagateEqualsDense<Model>(8);  // with the model's structural zeros skipped
}

TEST(StructuredAlgebra, InnovationCovarianceAndJosephEqualTheDenseForms) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Mat35 H = Mat35::Zero();
    H(0, 0) = 1.0;
    H(1, 2) = 1.0;
    for (int j = 0; j < 5; ++j) {
      if (((Model::kMeasurementColumns[2] >> j) & 1u) != 0) H(2, j) = n(rng);
    }
    const Mat5 P = randomSpd(rng);
    const Mat3 R = Eigen::Vector3d(0.1, 0.01, 0.5).asDiagonal();
    Mat35 HP;
    vse::estimator::multiplyHP<Model>(H, P, HP);
    EXPECT_LT((HP - H * P).cwiseAbs().maxCoeff(), 1e-12);
    Mat3 S;
    vse::estimator::innovationCovariance<Model>(HP, H, R, S);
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

TEST(ModelStructure, TheZerosAndUnitRowsOfFAndHAreWhatTheModelDeclares) {
  const Model model(vse::model::paperVehicle(), vse::model::ModelOptions{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int kinematic = 0;
  for (const double vx : {-3.0, 0.5, 2.0, 30.0}) {  // both lateral modes
    for (int trial = 0; trial < 20; ++trial) {
      Model::State x;
      x << vx, u(rng), 0.5 * u(rng), 3000 * u(rng), 3000 * u(rng);
      const Model::Input in(0.5 * u(rng), 5 * u(rng));
      const auto ctx = model.context(in, vx, vse::model::LateralMode::kDynamic);
      if (ctx.mode == vse::model::LateralMode::kKinematic) ++kinematic;
      const Mat5 F = model.transitionJacobian(ctx, x, 0.01);
      for (int i = 0; i < Model::kStates; ++i) {
        for (int j = 0; j < Model::kStates; ++j) {
          if (i >= Model::kRandomWalkStart) {
            EXPECT_EQ(F(i, j), i == j ? 1.0 : 0.0);
          }
          if (((Model::kTransitionColumns[i] >> j) & 1u) == 0) {
            EXPECT_EQ(F(i, j), 0.0);
          }
        }
      }
      const Mat35 H = model.measurementJacobian(ctx, x);
      for (int m = 0; m < Model::kMeasurements; ++m) {
        for (int j = 0; j < Model::kStates; ++j) {
          if (((Model::kMeasurementColumns[m] >> j) & 1u) == 0) {
            EXPECT_EQ(H(m, j), 0.0);
          }
        }
        const int k = Model::kUnitMeasurement[m];
        if (k < 0) continue;
        for (int j = 0; j < Model::kStates; ++j) EXPECT_EQ(H(m, j), j == k ? 1.0 : 0.0);
      }
    }
  }
  EXPECT_EQ(kinematic, 60) << "vx -3, 0.5 and 2 m/s are below the kinematic threshold";
}

}  // namespace
