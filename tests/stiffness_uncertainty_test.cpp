// The stiffness-uncertainty term (FilterConfig::stiffness_uncertainty,
// FilterCore::addStiffnessNoise) through the real interfaces: one predict adds exactly
// Gc s^2 Gc' (q_period / dt) to P in both filters, at 10 and 20 ms, and on the Magic Formula sine,
// where the MLP-RAEKF's sideslip sigma is far too small without it (docs/results-commentary.md),
// the term makes that sigma honest without costing accuracy.
#include <gtest/gtest.h>

#include <vector>

#include "maneuver.hpp"
#include "metrics.hpp"
#include "run_estimator.hpp"
#include "simulator.hpp"
#include "vse/estimator/techniques.hpp"

namespace {

using namespace vse;

constexpr double kStiffnessSd = 0.05;

// One predict (no measurement) from a cornering state, with the term and without: the two P
// differ by the term alone, evaluated at the prior with that step's context, times
// q_period / dt (exactly 1 at the default step).
template <typename Filter>
void expectOnePredictAddsTheTerm(double dt) {
  estimator::FilterConfig without = estimator::defaultConfig();
  without.dt = dt;
  without.x0 = {25.0, 0.3, 0.2, 500.0, -300.0};
  estimator::FilterConfig with = without;
  with.stiffness_uncertainty = kStiffnessSd;
  Filter a(with), b(without);
  const typename Filter::Input u(0.05, 1.0);
  typename Filter::Measurement y;
  y.value.setZero();
  y.present = 0;
  a.step(u, y);
  b.step(u, y);

  const auto& model = a.model();
  typename Filter::Model::State x0;
  for (int i = 0; i < 5; ++i) x0(i) = with.x0[static_cast<std::size_t>(i)];
  const auto context = model.context(u, x0(0), model::LateralMode::kDynamic);
  const auto G = model.stiffnessJacobian(context, x0, a.dt());
  const Eigen::Matrix<double, 5, 5> expected =
      kStiffnessSd * kStiffnessSd * (with.q_period / dt) * G * G.transpose();
  const Eigen::Matrix<double, 5, 5> added = a.covariance() - b.covariance();
  ASSERT_GT(expected(1, 1), 0.0) << "the tires carry a lateral force here";
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(added(i, j), expected(i, j), 1e-9 * expected.cwiseAbs().maxCoeff() + 1e-18)
          << "P(" << i << "," << j << ")";
    }
  }
  EXPECT_EQ(a.state(), b.state()) << "the term changes P only";
}

TEST(StiffnessUncertainty, OnePredictAddsTheTermInTheEkf) {
  for (const double dt : {0.01, 0.02}) expectOnePredictAddsTheTerm<estimator::FixedEkf<double>>(dt);
}

TEST(StiffnessUncertainty, OnePredictAddsTheTermInTheUkf) {
  for (const double dt : {0.01, 0.02}) expectOnePredictAddsTheTerm<estimator::FixedUkf<double>>(dt);
}

struct Figures {
  double beta_rmse;  // rad
  double beta_nees;  // mean (beta error / sd_beta)^2, 1 if the sigma is right
};

Figures runSine(double stiffness_sd) {
  tools::SimulationConfig sc;  // Magic Formula truth
  sc.car.mu = 0.8;
  sc.seed = 1;
  tools::Maneuver m;
  EXPECT_TRUE(tools::Maneuver::builtIn("sine", sc.car, sc.initial_speed, m));
  const auto samples = tools::simulate(m, sc);
  std::vector<double> beta_true;
  for (const auto& s : samples) beta_true.push_back(s.beta_true);
  estimator::FilterConfig c = estimator::defaultConfig();
  c.stiffness_uncertainty = stiffness_sd;
  const tools::SensorLog log = tools::toSensorLog(samples);
  const auto rows =
      tools::runFilter<estimator::MlpRaekf<double>>(log, tools::withInitialSpeed(c, log));
  std::vector<double> z2;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double z = (rows[i].beta - beta_true[i]) / rows[i].sd_beta;
    z2.push_back(z * z);
  }
  return {tools::rmse(tools::sideslipSeries(rows), beta_true), tools::mean(z2)};
}

TEST(StiffnessUncertainty, MakesTheMlpRaekfSideslipSigmaHonestWithRealTires) {
  const Figures without = runSine(0.0);
  const Figures with = runSine(kStiffnessSd);
  std::printf(
      "Magic Formula sine, mu 0.8, MLP-RAEKF, seed 1: beta RMSE %.3e -> %.3e rad, beta NEES "
      "%.2f -> %.2f\n",
      without.beta_rmse, with.beta_rmse, without.beta_nees, with.beta_nees);
  EXPECT_GT(without.beta_nees, 5.0) << "the problem the term is for";
  EXPECT_LT(with.beta_nees, 2.0);
  EXPECT_LT(with.beta_rmse, 1.1 * without.beta_rmse);
}

}  // namespace
