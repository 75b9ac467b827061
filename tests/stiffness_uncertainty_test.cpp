// The stiffness-uncertainty terms (FilterConfig::stiffness_uncertainty and lowest_friction,
// FilterCore::addStiffnessNoise and addStiffnessMeasurementNoise) through the real interfaces:
// one predict adds exactly Gc s^2 Gc' (q_period / dt) to P in both filters, at 10 and 20 ms; one
// update adds (Ga_f sd_f)^2 + (Ga_r sd_r)^2 to the ay innovation's variance, with sd the grip
// used's if lowest_friction is set; and on Magic Formula runs, where the MLP-RAEKF's sideslip
// sigma is far too small without them (docs/results-commentary.md), the terms make that sigma
// honest without costing accuracy.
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

// One step that fuses ay alone, against a step that fuses nothing from the same prior: the ay
// innovation variance it reports is H P- H' + R + the stiffness term, P- the other's covariance.
// The EKF's S is exactly that; the UKF's takes H P- H' from its sigma points, to within its
// linearisation error, which is checked to be small next to the term.
template <typename Filter>
void expectOneUpdateAddsTheAyTerm(double lowest_friction, double tolerance) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.x0 = {25.0, 0.3, 0.2, 500.0, -300.0};
  c.stiffness_uncertainty = kStiffnessSd;
  c.lowest_friction = lowest_friction;
  Filter predicted(c), updated(c);
  const typename Filter::Input u(0.05, 1.0);
  typename Filter::Measurement none;
  none.present = 0;
  predicted.step(u, none);
  typename Filter::Measurement ay_only;
  ay_only.present = 1u << Filter::Model::kMeasAy;
  const auto& model = predicted.model();
  typename Filter::Model::State x0, x_pred = predicted.state();
  for (int i = 0; i < 5; ++i) x0(i) = c.x0[static_cast<std::size_t>(i)];
  const auto context = model.context(u, x0(0), model::LateralMode::kDynamic);
  ay_only.value(Filter::Model::kMeasAy) = model.measure(context, x_pred)(Filter::Model::kMeasAy);
  ASSERT_EQ(predicted.status().faults & ~estimator::kPredictOnly, 0u) << predicted.status().faults;
  const auto& status = updated.step(u, ay_only);
  ASSERT_EQ(status.fused, ay_only.present);

  double sd[2] = {kStiffnessSd, kStiffnessSd};  // at the prior, as the filters take it
  if (lowest_friction > 0.0) {
    const auto e = model.saturationStiffnessError(context, x0, 1.0 / lowest_friction);
    ASSERT_GT(e.front, 0.0);
    sd[0] = std::sqrt(kStiffnessSd * kStiffnessSd + e.front * e.front);
    sd[1] = std::sqrt(kStiffnessSd * kStiffnessSd + e.rear * e.rear);
  }
  const auto ga = model.ayStiffnessJacobian(context, x_pred);
  const double term = ga.front * sd[0] * ga.front * sd[0] + ga.rear * sd[1] * ga.rear * sd[1];
  const Eigen::Matrix<double, 1, 5> H =
      model.measurementJacobian(context, x_pred).row(Filter::Model::kMeasAy);
  const double hph = (H * predicted.covariance() * H.transpose())(0, 0);
  const double r = estimator::effectiveR0(c)[Filter::Model::kMeasAy];
  const double reported = status.innovation_variance[Filter::Model::kMeasAy];
  EXPECT_GT(term, 1e-3 * (hph + r)) << "the term is large enough to see";
  EXPECT_NEAR(reported - hph - r, term, tolerance * term);
}

TEST(StiffnessUncertainty, OneUpdateAddsTheAyTermInTheEkf) {
  for (const double mu : {0.0, 0.4})
    expectOneUpdateAddsTheAyTerm<estimator::FixedEkf<double>>(mu, 1e-9);
}

TEST(StiffnessUncertainty, OneUpdateAddsTheAyTermInTheUkf) {
  for (const double mu : {0.0, 0.4})
    expectOneUpdateAddsTheAyTerm<estimator::FixedUkf<double>>(mu, 0.02);
}

struct Figures {
  double beta_rmse;  // rad
  double beta_nees;  // mean (beta error / sd_beta)^2, 1 if the sigma is right
};

Figures runSine(double stiffness_sd, double mu = 0.8, double lowest_friction = 0.0) {
  tools::SimulationConfig sc;  // Magic Formula truth
  sc.car.mu = mu;
  sc.seed = 1;
  tools::Maneuver m;
  EXPECT_TRUE(tools::Maneuver::builtIn("sine", sc.car, sc.initial_speed, m));
  const auto samples = tools::simulate(m, sc);
  std::vector<double> beta_true;
  for (const auto& s : samples) beta_true.push_back(s.beta_true);
  estimator::FilterConfig c = estimator::defaultConfig();
  c.stiffness_uncertainty = stiffness_sd;
  c.lowest_friction = lowest_friction;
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

// A term fixes a too-small sigma: without it the beta NEES is over 5, with it under 2, and the
// beta error is no more than 10 % larger.
void expectTheTermMakesTheSigmaHonest(const char* what, const Figures& without,
                                      const Figures& with) {
  std::printf("%s: beta RMSE %.3e -> %.3e rad, beta NEES %.2f -> %.2f\n", what, without.beta_rmse,
              with.beta_rmse, without.beta_nees, with.beta_nees);
  EXPECT_GT(without.beta_nees, 5.0) << "the problem the term is for";
  EXPECT_LT(with.beta_nees, 2.0);
  EXPECT_LT(with.beta_rmse, 1.1 * without.beta_rmse);
}

TEST(StiffnessUncertainty, MakesTheMlpRaekfSideslipSigmaHonestWithRealTires) {
  expectTheTermMakesTheSigmaHonest("Magic Formula sine, mu 0.8, MLP-RAEKF, seed 1, S 0 -> 0.05",
                                   runSine(0.0), runSine(kStiffnessSd));
}

// On a wet road the sine's 0.3 g uses up to about 0.8 of the grip, where a Magic Formula tire
// needs a third more slip angle than the linear one for its force: sd_beta is too small there
// however well the stiffness is known at small slip, unless the filter allows for a road as
// slippery as this one.
TEST(StiffnessUncertainty, LowestFrictionMakesTheSideslipSigmaHonestNearTheLimit) {
  expectTheTermMakesTheSigmaHonest(
      "Magic Formula sine, mu 0.4, MLP-RAEKF, seed 1, lowest friction 0 -> 0.4", runSine(0.0, 0.4),
      runSine(0.0, 0.4, 0.4));
}

}  // namespace
