// Points 8 and 9: the same input gives bit-identical output, and the float build stays finite
// and close to double on the golden input (the measured deviations are pinned here and quoted
// in docs/estimator.md).
#include <gtest/gtest.h>

#include <cstring>

#include "run_estimator.hpp"
#include "sensor_log.hpp"

#ifndef VSE_TEST_DATA_DIR
#error "VSE_TEST_DATA_DIR must point at tests/data"
#endif

namespace {

using namespace vse;

tools::SensorLog exampleLog() {
  std::string text, error;
  EXPECT_TRUE(tools::readText(std::string(VSE_TEST_DATA_DIR) + "/example_sine.csv", text, error))
      << error;
  tools::SensorLog log;
  tools::ParseError perr;
  EXPECT_TRUE(tools::parseSensorLog(text, log, perr)) << perr.message;
  return log;
}

estimator::FilterConfig configFor(const tools::SensorLog& log) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.dt = tools::meanPeriod(log);
  return tools::withInitialSpeed(c, log);
}

bool bitIdentical(const std::vector<tools::EstimateRow>& a,
                  const std::vector<tools::EstimateRow>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].x, b[i].x, sizeof a[i].x) != 0) return false;
    if (std::memcmp(a[i].sd, b[i].sd, sizeof a[i].sd) != 0) return false;
    if (std::memcmp(&a[i].nis, &b[i].nis, sizeof a[i].nis) != 0) return false;
    if (a[i].faults != b[i].faults) return false;
  }
  return true;
}

TEST(Determinism, TwoRunsAreBitIdenticalForEveryTechnique) {
  const tools::SensorLog log = exampleLog();
  const estimator::FilterConfig c = configFor(log);
  for (const estimator::Technique t : estimator::kAllTechniques) {
    for (bool single : {false, true}) {
      EXPECT_TRUE(bitIdentical(tools::runTechnique(t, single, log, c),
                               tools::runTechnique(t, single, log, c)))
          << t.name() << (single ? " float" : " double");
    }
  }
}

// Float against double on the golden input, per technique. Measured on x86-64 (g++ 12, -O2):
//   EKF, CM-RAEKF, UKF, CM-RAUKF, MLP-RAUKF   max |d beta| <= 4e-8 rad, max |d r| <= 5e-8 rad/s
//   MLP-RAEKF                                  max |d beta| 3.1e-7 rad, max |d r| 9.2e-7 rad/s
// The MLP-RAEKF adapts Q at every step from a 50-step window, so float's rounding reaches its
// state through Q as well; it is bounded at 3x its figure. (Until session 7 its Q fell back from
// a full eq 64 candidate to the diagonal whenever the candidate lost definiteness: a switch that
// amplified last-bit differences to 6.9e-4 rad and 1.5e-2 rad/s here. Its Q is now adapted on
// the diagonal, a continuous update.)
TEST(FloatBuild, StaysFiniteAndCloseToDouble) {
  const tools::SensorLog log = exampleLog();
  const estimator::FilterConfig c = configFor(log);
  for (const estimator::Technique t : estimator::kAllTechniques) {
    const auto d = tools::runTechnique(t, false, log, c);
    const auto s = tools::runTechnique(t, true, log, c);
    double beta = 0.0, r = 0.0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      for (double v : s[i].x) ASSERT_TRUE(std::isfinite(v));
      beta = std::max(beta, std::abs(d[i].beta - s[i].beta));
      r = std::max(r, std::abs(d[i].x[2] - s[i].x[2]));
    }
    std::printf("%-10s float - double: max |d beta| %.2e rad, max |d r| %.2e rad/s\n",
                std::string(t.name()).c_str(), beta, r);
    const bool windowed_q =
        t.filter == estimator::FilterKind::kEkf && t.adapt == estimator::AdaptKind::kMlp;
    EXPECT_LT(beta, windowed_q ? 1e-6 : 1e-7) << t.name();
    EXPECT_LT(r, windowed_q ? 3e-6 : 1e-7) << t.name();
  }
}

}  // namespace
