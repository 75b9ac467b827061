// Point 2: on a linear model the EKF is a textbook Kalman filter (to 1e-12) and so is the UKF
// (to 1e-9 for alpha >= 0.1; the paper's alpha = 0.005 costs digits: measured and bounded here);
// on the nonlinear model the UKF agrees with the EKF to first order when the noise is small.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "test_support.hpp"
#include "vse/estimator/ekf.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/estimator/ukf.hpp"
#include "vse/model/truth_model.hpp"

namespace {

using namespace vse;
using estimator::FixedNoise;
using test::LinearModel;
using test::Mat3;
using test::Mat5;
using test::Vec3;
using test::Vec5;

// The textbook filter: x = A x + B u(k-1) (the previous step's input held, eq 26; the first
// step has none and takes its own); P = A P A' + Q; K = P C' (C P C' + R)^-1;
// x += K (y - C x); P = (I - K C) P.
struct TextbookKf {
  Vec5 x;
  Mat5 P, Q;
  Mat3 R;
  Eigen::Vector2d u_held = Eigen::Vector2d::Zero();
  bool held = false;
  void step(const LinearModel<double>& m, const Eigen::Vector2d& u, const Vec3& y) {
    x = m.A * x + m.B * (held ? u_held : u);
    u_held = u;
    held = true;
    P = m.A * P * m.A.transpose() + Q;
    const Mat3 S = m.C * P * m.C.transpose() + R;
    const Eigen::Matrix<double, 5, 3> K = P * m.C.transpose() * S.inverse();
    x += K * (y - m.C * x);
    P = (Mat5::Identity() - K * m.C) * P;
  }
};

struct Data {
  std::vector<Eigen::Vector2d> u;
  std::vector<Vec3> y;
};

Data simulate(const LinearModel<double>& m, const estimator::FilterConfig& c, int steps) {
  tools::GaussianNoise noise(42);
  Mat5 Q = Mat5::Zero();
  Mat3 R = Mat3::Zero();
  for (int i = 0; i < 5; ++i) Q(i, i) = c.q0[i];
  for (int i = 0; i < 3; ++i) R(i, i) = c.r0[i];
  Vec5 x = Vec5::Zero();
  Data d;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector2d u(std::sin(0.05 * k), std::cos(0.03 * k));
    d.u.push_back(u);
    d.y.push_back(m.C * x + test::sample<3>(noise, R));
    x = m.A * x + m.B * u + test::sample<5>(noise, Q);  // u held over the step (eq 26)
  }
  return d;
}

TextbookKf textbook(const estimator::FilterConfig& c) {
  TextbookKf kf;
  kf.x = Vec5(c.x0.data());
  kf.P = Vec5(c.p0.data()).asDiagonal();
  kf.Q = Vec5(c.q0.data()).asDiagonal();
  kf.R = Vec3(c.r0.data()).asDiagonal();
  return kf;
}

// Largest error relative to the size of the reference, over all steps, for state and P. The
// textbook filter's Q is the configured one plus extra_q.
template <typename Filter>
std::pair<double, double> compareWithTextbook(const estimator::FilterConfig& c, int steps,
                                              const Mat5& extra_q = Mat5::Zero()) {
  const LinearModel<double> model;
  const Data d = simulate(model, c, steps);
  Filter filter(model, c);
  TextbookKf kf = textbook(c);
  kf.Q += extra_q;
  double worst_x = 0.0, worst_p = 0.0;
  for (int k = 0; k < steps; ++k) {
    filter.step(d.u[k], estimator::MeasurementSample<double>::all(d.y[k]));
    kf.step(model, d.u[k], d.y[k]);
    worst_x = std::max(worst_x, (filter.state() - kf.x).cwiseAbs().maxCoeff() /
                                    std::max(1.0, kf.x.cwiseAbs().maxCoeff()));
    worst_p = std::max(
        worst_p, (filter.covariance() - kf.P).cwiseAbs().maxCoeff() / kf.P.cwiseAbs().maxCoeff());
  }
  return {worst_x, worst_p};
}

// Input noise (FilterConfig::input_noise) is process noise through the input matrix: each filter
// with it equals the textbook filter whose Q is Q + B diag(sd^2) B'.
TEST(LinearFilter, InputNoiseIsProcessNoiseThroughTheInputMatrix) {
  using Ekf = estimator::Ekf<double, LinearModel, FixedNoise>;
  using Ukf = estimator::Ukf<double, LinearModel, FixedNoise>;
  estimator::FilterConfig c = test::linearConfig();
  c.input_noise = {0.3, 0.2};  // B diag(sd^2) B' is then of Q's size
  const Eigen::Vector2d variance(0.3 * 0.3, 0.2 * 0.2);
  const LinearModel<double> model;
  const Mat5 input_q = model.B * variance.asDiagonal() * model.B.transpose();
  const auto [ex, ep] = compareWithTextbook<Ekf>(c, 500, input_q);
  EXPECT_LT(ex, 1e-12);
  EXPECT_LT(ep, 1e-12);
  const auto [ux, up] = compareWithTextbook<Ukf>(c, 500, input_q);
  EXPECT_LT(ux, 1e-9);
  EXPECT_LT(up, 1e-9);
  // And the term matters: the textbook filter with Q alone differs.
  EXPECT_GT(compareWithTextbook<Ekf>(c, 500).second, 1e-3);
}

TEST(LinearFilter, EkfIsTheTextbookKalmanFilter) {
  const auto [ex, ep] = compareWithTextbook<estimator::Ekf<double, LinearModel, FixedNoise>>(
      test::linearConfig(), 500);
  EXPECT_LT(ex, 1e-12);
  EXPECT_LT(ep, 1e-12);
}

TEST(LinearFilter, UkfIsTheTextbookKalmanFilterForModerateAlpha) {
  for (double alpha : {1.0, 0.5, 0.1}) {
    estimator::FilterConfig c = test::linearConfig();
    c.unscented = {alpha, 2.0, 0.0};
    const auto [ex, ep] =
        compareWithTextbook<estimator::Ukf<double, LinearModel, FixedNoise>>(c, 500);
    EXPECT_LT(ex, 1e-9) << "alpha " << alpha;
    EXPECT_LT(ep, 1e-9) << "alpha " << alpha;
  }
}

// The paper's alpha = 0.005, kappa = 0.01: W0m = lambda / (n + lambda) is about -4e4, and the
// sigma points sit 0.011 sigma from the mean. Summed naively (eq 39-40) the mean and covariance
// are differences of numbers 1e4 times larger than themselves; accumulated as deviations from
// the central point (ukf.hpp) they keep their digits. Measured: 2.4e-11 relative on x and
// 3.4e-13 on P over 500 steps, against 2.7e-15 and 2.1e-14 with the default alpha = 1. The
// documented tolerance for the paper's weights is therefore the same 1e-9.
TEST(LinearFilter, PaperUnscentedWeightsCostDigits) {
  estimator::FilterConfig c = test::linearConfig();
  c.unscented = {0.005, 2.0, 0.01};
  const auto [ex, ep] =
      compareWithTextbook<estimator::Ukf<double, LinearModel, FixedNoise>>(c, 500);
  EXPECT_LT(ex, 1e-9);
  EXPECT_LT(ep, 1e-9);
  estimator::Ukf<double, LinearModel, FixedNoise> paper(LinearModel<double>{}, c);
  EXPECT_LT(paper.weightMean0(), -3.9e4);
  const auto [dx, dp] = compareWithTextbook<estimator::Ukf<double, LinearModel, FixedNoise>>(
      test::linearConfig(), 500);
  EXPECT_LT(dx, ex) << "the default weights must be more accurate than the paper's";
  EXPECT_LT(dp, ep) << "the default weights must be more accurate than the paper's";
  std::printf("paper alpha: x %.2e, P %.2e relative; default alpha: x %.2e, P %.2e\n", ex, ep, dx,
              dp);
}

// Nonlinear model, small noise: EKF and UKF estimates agree to first order, i.e. their
// difference is a small fraction of the estimate's own standard deviation.
TEST(NonlinearFilter, UkfAgreesWithEkfForSmallNoise) {
  model::VehicleParams car = model::paperVehicle();
  const model::TruthModel truth(car);
  estimator::FilterConfig c = estimator::defaultConfig();
  c.r0 = {1e-4, 1e-6, 1e-4};
  estimator::FixedEkf<double> ekf(c);
  estimator::FixedUkf<double> ukf(c);
  model::TruthState s{30.0, 0.0, 0.0};
  tools::GaussianNoise noise(7);
  double worst_ratio = 0.0;
  for (int k = 0; k < 800; ++k) {
    const double t = 0.01 * k;
    const double delta = 0.01 * std::sin(2.0 * 3.14159 * 0.5 * t);
    const model::TruthForces f = truth.forces(s, delta, 0.0);
    const Vec3 y(s.vx + 0.01 * noise.normal(), s.r + 1e-3 * noise.normal(),
                 f.ay + 0.01 * noise.normal());
    const Eigen::Vector2d u(delta, 0.0);
    ekf.step(u, estimator::MeasurementSample<double>::all(y));
    ukf.step(u, estimator::MeasurementSample<double>::all(y));
    for (int i = 0; i < 10; ++i) s = truth.step(s, delta, 0.0, 0.001);
    if (k > 100) {
      const double sd = ekf.standardDeviation(1);
      worst_ratio = std::max(worst_ratio, std::abs(ekf.state()(1) - ukf.state()(1)) / sd);
    }
  }
  EXPECT_LT(worst_ratio, 0.05) << "UKF and EKF Vy differ by more than 5 % of one sigma";
}

}  // namespace
