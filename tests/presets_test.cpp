// The paper's tunables (x0 with 50 kN force guesses, Q0 = R0 = 0.64 I, UKF alpha 0.005) against
// the default preset, on the committed example log: both run finite; the default is more
// accurate, and the paper preset's R0 (0.8 rad/s sigma on a yaw-rate sensor good to 3e-3) shows
// as a NIS far below its expected 3. The command-line words for the Q form: what each
// technique reports it adapts. R0 is never below its floors, and Q0 is per 10 ms, not per step.
#include <gtest/gtest.h>

#include <cmath>

#include "example_log.hpp"
#include "metrics.hpp"
#include "run_estimator.hpp"
#include "vse/estimator/techniques.hpp"

namespace {

using namespace vse;

TEST(Presets, DefaultBeatsThePapersTunablesOnTheExampleLog) {
  const tools::SensorLog log = test::exampleLog();
  ASSERT_FALSE(log.rows.empty());
  for (auto filter : {estimator::FilterKind::kEkf, estimator::FilterKind::kUkf}) {
    const estimator::Technique t{filter, estimator::AdaptKind::kNone};
    estimator::FilterConfig paper = estimator::paperConfig(), sane = estimator::defaultConfig();
    paper.dt = sane.dt = tools::meanPeriod(log);
    const auto p = tools::runTechnique(t, false, log, tools::withInitialSpeed(paper, log));
    const auto d = tools::runTechnique(t, false, log, tools::withInitialSpeed(sane, log));
    const std::vector<double> beta_true = log.extraSeries("beta_true");
    ASSERT_FALSE(beta_true.empty());
    const double beta_paper = tools::rmse(tools::sideslipSeries(p), beta_true);
    const double beta_default = tools::rmse(tools::sideslipSeries(d), beta_true);
    double nis_paper = 0.0;
    for (const auto& e : p) nis_paper += e.nis / static_cast<double>(p.size());
    std::printf("%s: beta RMSE paper preset %.2e rad, default %.2e rad; paper mean NIS %.3f\n",
                std::string(t.name()).c_str(), beta_paper, beta_default, nis_paper);
    EXPECT_LT(beta_default, beta_paper) << t.name();
    EXPECT_LT(nis_paper, 0.1) << t.name() << ": R0 = 0.64 I overstates the sensor noise";
    for (const auto& e : p) ASSERT_TRUE(std::isfinite(e.beta));
  }
}

TEST(Presets, EachTechniqueReportsTheFormOfTheQItAdapts) {
  using estimator::AdaptKind;
  using estimator::FilterKind;
  estimator::FilterConfig c = estimator::defaultConfig();
  EXPECT_FALSE(estimator::setQForm("upper", c));
  EXPECT_FALSE(c.diagonal_q);
  for (const char* form : {"full", "diagonal"}) {
    ASSERT_TRUE(estimator::setQForm(form, c));
    EXPECT_EQ(c.diagonal_q, std::string_view(form) == "diagonal");
    for (const estimator::Technique t : estimator::kAllTechniques) {
      const std::string_view expected = t.adapt == AdaptKind::kNone ? "none"
                                        : t.adapt == AdaptKind::kMlp && t.filter == FilterKind::kEkf
                                            ? "diagonal"  // the MLP-EKF's Q is always diagonal
                                            : form;
      EXPECT_EQ(estimator::adaptedQForm(t, c), expected) << t.name() << " " << form;
      estimator::FilterConfig r_only = c;
      ASSERT_TRUE(estimator::setAdaptedNoise("r", r_only));
      EXPECT_STREQ(estimator::adaptedQForm(t, r_only), "none") << t.name();
    }
  }
}

// An R0 below what its sensor resolves (the floor; the firmware raises it to the signal's
// quantisation noise) starts, and by default stays, at the floor; one above it is kept as given.
TEST(Presets, AnR0BelowItsFloorStartsAtTheFloor) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.r0 = {1e-8, 2e-5, 1e-9};
  c.bounds.r_floor = {1e-6, 1e-8, 4e-6};
  const std::array<double, 3> expected = {1e-6, 2e-5, 4e-6};
  EXPECT_EQ(estimator::effectiveR0(c), expected);
  const estimator::MlpRaekf<double> ekf(c);
  const estimator::CmRaukf<float> ukf(c);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ekf.measurementNoise()(i, i), expected[i]) << i;
    EXPECT_EQ(ukf.measurementNoise()(i, i), static_cast<float>(expected[i])) << i;
  }
}

// Q0 is given per q_period (10 ms) of driving, not per step: a filter stepping at 20 ms (a 50 Hz
// bus) holds twice the variance a step, one at 5 ms half, so that a random walk grows by the same
// variance per second. The axle forces are pure random walks (eq 14: dFx = 0), so after 1 s
// without measurements their variance is P0 + Q0 (1 s / q_period), whatever the step.
TEST(Presets, Q0IsPerQPeriodSoARandomWalkGrowsTheSamePerSecondAtAnyStep) {
  for (const double dt : {0.005, 0.01, 0.02}) {
    estimator::FilterConfig c = estimator::defaultConfig();
    c.dt = dt;
    estimator::FixedEkf<double> ekf(c);
    const double per_step = dt / c.q_period;
    for (int i = 0; i < 5; ++i) {
      EXPECT_DOUBLE_EQ(ekf.processNoise()(i, i), c.q0[static_cast<std::size_t>(i)] * per_step)
          << "dt " << dt << ", state " << i;
    }
    estimator::FixedEkf<double>::Measurement none;
    none.value.setZero();
    none.present = 0;
    const long steps = std::lround(1.0 / dt);
    for (long k = 0; k < steps; ++k) ekf.step(estimator::FixedEkf<double>::Input(0.0, 0.0), none);
    for (int i = 3; i < 5; ++i) {
      const double expected = c.p0[static_cast<std::size_t>(i)] +
                              c.q0[static_cast<std::size_t>(i)] * (1.0 / c.q_period);
      EXPECT_NEAR(ekf.covariance(i, i), expected, 1e-9 * expected)
          << "dt " << dt << ", state " << i;
    }
  }
  estimator::FilterConfig at_q_period = estimator::defaultConfig();
  ASSERT_EQ(at_q_period.dt, at_q_period.q_period);
  EXPECT_EQ(estimator::FixedEkf<double>(at_q_period).processNoise()(1, 1), at_q_period.q0[1])
      << "exactly Q0 at the period Q0 is given for";
}

}  // namespace
