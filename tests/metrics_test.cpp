// Issue 3, point 4: the evaluation's metrics on hand-computed cases, and the sensitivity index
// by central difference against the analytic one on the linear single-track model.
#include <gtest/gtest.h>

#include "maneuver.hpp"
#include "metrics.hpp"
#include "vse/model/tire.hpp"

namespace {

using namespace vse;

TEST(Metrics, RmseAndFriendsOnHandComputedCases) {
  // Errors 1, -1, 3, -3: RMSE sqrt((1 + 1 + 9 + 9) / 4) = sqrt(5).
  EXPECT_DOUBLE_EQ(tools::rmse({1, 1, 3, -3}, {0, 2, 0, 0}), std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(tools::maxAbsError({1, 1, 3, -3}, {0, 2, 0, 0}), 3.0);
  EXPECT_DOUBLE_EQ(tools::mean({1, 2, 3, 6}), 3.0);
  EXPECT_DOUBLE_EQ(tools::standardDeviation({1, 2, 3, 6}), std::sqrt(14.0 / 3.0));
  EXPECT_TRUE(std::isnan(tools::rmse({1.0}, {1.0, 2.0})));
}

TEST(Metrics, TimeToConverge) {
  const std::vector<double> t = {0, 1, 2, 3, 4};
  // |error| = 5, 0.5, 2, 0.5, 0.1 against tolerance 1: settles after the sample at t = 2.
  EXPECT_DOUBLE_EQ(tools::timeToConverge(t, {5, 0.5, 2, 0.5, 0.1}, {0, 0, 0, 0, 0}, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(tools::timeToConverge(t, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}, 1.0), 0.0);
  EXPECT_TRUE(std::isnan(tools::timeToConverge(t, {0, 0, 0, 0, 5}, {0, 0, 0, 0, 0}, 1.0)));
}

TEST(Metrics, BinnedMeansOnAHandComputedCase) {
  tools::BinnedMeans b({0.5, 1.0});  // bins (-inf, 0.5), [0.5, 1), [1, inf)
  b.add(0.1, 2.0);
  b.add(0.5, 3.0);  // an edge opens the bin above it
  b.add(0.9, 5.0);
  b.add(1.0, 7.0);
  b.add(4.0, 9.0);
  ASSERT_EQ(b.bins(), 3u);
  EXPECT_EQ(b.count(0), 1u);
  EXPECT_EQ(b.count(1), 2u);
  EXPECT_EQ(b.count(2), 2u);
  EXPECT_DOUBLE_EQ(b.mean(0), 2.0);
  EXPECT_DOUBLE_EQ(b.mean(1), 4.0);
  EXPECT_DOUBLE_EQ(b.mean(2), 8.0);
  tools::BinnedMeans pooled({0.5, 1.0});
  EXPECT_TRUE(std::isnan(pooled.mean(0)));
  pooled.add(0.2, 4.0);
  pooled.add(b);  // (2 + 4) / 2 in bin 0; the others as b's
  EXPECT_DOUBLE_EQ(pooled.mean(0), 3.0);
  EXPECT_DOUBLE_EQ(pooled.mean(2), 8.0);
  EXPECT_EQ(pooled.total(), 6u);
  EXPECT_DOUBLE_EQ(pooled.overallMean(), 30.0 / 6.0);  // (4 + 2 + 3 + 5 + 7 + 9) / 6
}

TEST(Metrics, SensitivityIndexOfAPowerLawIsItsExponent) {
  // O = c P^k has SI = k exactly.
  EXPECT_NEAR(tools::sensitivityIndex([](double p) { return 3.0 * p * p * p; }, 2.0), 3.0, 1e-3);
  EXPECT_NEAR(tools::sensitivityIndex([](double p) { return 1.0 / p; }, 5.0), -1.0, 1e-3);
}

// Steady-state sideslip of the linear single-track model at speed V and steer delta:
//   beta = delta (lr - m lf V^2 / (Cr L)) / (L + K V^2),  K = m (lr / Cf - lf / Cr) / L,
// with Cf, Cr fixed (not rescaled with the CG). Its derivative in m is analytic.
struct Linear {
  double m, lf, lr, cf, cr;
  double beta(double V, double delta) const {
    const double L = lf + lr, K = m * (lr / cf - lf / cr) / L;
    return delta * (lr - m * lf * V * V / (cr * L)) / (L + K * V * V);
  }
};

TEST(Metrics, SensitivityMatchesTheAnalyticIndexOnTheLinearModel) {
  const Linear base{1420.0, 1.01, 1.56, 1.58e5, 1.09e5};
  const double V = 30.0, delta = 0.01;
  auto beta_of_m = [&](double m) {
    Linear l = base;
    l.m = m;
    return l.beta(V, delta);
  };
  // Analytic d beta / d m: beta = delta (lr - a m) / (L + b m) with a = lf V^2 / (Cr L),
  // b = (lr / Cf - lf / Cr) V^2 / L.
  const double L = base.lf + base.lr;
  const double a = base.lf * V * V / (base.cr * L);
  const double b = (base.lr / base.cf - base.lf / base.cr) * V * V / L;
  const double num = base.lr - a * base.m, den = L + b * base.m;
  const double dbeta_dm = delta * (-a * den - num * b) / (den * den);
  const double analytic = base.m / base.beta(V, delta) * dbeta_dm;
  EXPECT_NEAR(tools::sensitivityIndex(beta_of_m, base.m), analytic, 1e-3 * std::abs(analytic));
}

}  // namespace
