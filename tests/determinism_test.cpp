// Points 8 and 9: the same input gives bit-identical output, and the float build stays finite
// and close to double on the golden input (the measured deviations are pinned here and quoted
// in docs/estimator.md).
#include <gtest/gtest.h>

#include <cstring>

#include "example_log.hpp"
#include "run_estimator.hpp"

namespace {

using namespace vse;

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
  const tools::SensorLog log = test::exampleLog();
  const estimator::FilterConfig c = configFor(log);
  for (const estimator::Technique t : estimator::kAllTechniques) {
    for (bool single : {false, true}) {
      EXPECT_TRUE(bitIdentical(tools::runTechnique(t, single, log, c),
                               tools::runTechnique(t, single, log, c)))
          << t.name() << (single ? " float" : " double");
    }
  }
}

// Float against double on the golden input, per technique, default tunables (adaptive
// techniques adapt Q). Measured in session 9 (g++ 12, -O2): every technique within
// max |d beta| 2.0e-8 rad and max |d r| 6.4e-8 rad/s on x86-64 and aarch64, but for the
// CM-RAUKF on aarch64: 4.05e-6 rad and 1.48e-5 rad/s. CM's Q falls back from its unbiased
// (eq 55) to its biased form (eq 57) whenever the first loses definiteness, a switch that
// float's rounding can move, and libm's last bits decide where (session 8, x86-64: the same
// 4.1e-6 rad; session 9's input-noise term happened to remove it there). Bounded at about 3x
// the figure. (Until session 7 the MLP-RAEKF's Q had such a switch too, full candidate to
// diagonal: 6.9e-4 rad and 1.5e-2 rad/s here.)
TEST(FloatBuild, StaysFiniteAndCloseToDouble) {
  const tools::SensorLog log = test::exampleLog();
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
    const bool switching_q =
        t.filter == estimator::FilterKind::kUkf && t.adapt == estimator::AdaptKind::kCm;
    EXPECT_LT(beta, switching_q ? 1.5e-5 : 1e-7) << t.name();
    EXPECT_LT(r, switching_q ? 5e-5 : 1e-7) << t.name();
  }
}

}  // namespace
