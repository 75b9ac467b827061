// The input-noise term (FilterConfig::input_noise, FilterCore::addInputNoise) through the real
// interfaces: the simulator's matched J-turn, whose ax noise reaches the lateral dynamics through
// eq 9's load transfer (docs/results-commentary.md), run by the default technique with the term
// and without it. The term must make the estimate both more accurate in r and more consistent.
#include <gtest/gtest.h>

#include <vector>

#include "maneuver.hpp"
#include "metrics.hpp"
#include "run_estimator.hpp"
#include "simulator.hpp"

namespace {

using namespace vse;

struct Figures {
  double r_rmse;     // rad/s
  double mean_nees;  // 5 dof
};

Figures runJTurn(bool input_noise) {
  tools::SimulationConfig sc;
  sc.truth = tools::TruthMode::kMatched;
  sc.seed = 1;
  tools::Maneuver m;
  EXPECT_TRUE(tools::Maneuver::builtIn("jturn", sc.car, sc.initial_speed, m));
  const auto samples = tools::simulate(m, sc);
  tools::TruthStates truth;
  std::vector<double> r_true;
  for (const auto& s : samples) {
    truth.push_back({s.vx_true, s.vy_true, s.r_true, s.fxf_true, s.fxr_true});
    r_true.push_back(s.r_true);
  }
  estimator::FilterConfig c = estimator::defaultConfig();
  if (!input_noise) c.input_noise = {0.0, 0.0};
  const tools::SensorLog log = tools::toSensorLog(samples);
  const auto rows =
      tools::runFilter<estimator::MlpRaekf<double>>(log, tools::withInitialSpeed(c, log), &truth);
  std::vector<double> nees;
  for (const auto& row : rows) nees.push_back(row.nees);
  return {tools::rmse(tools::stateSeries(rows, 2), r_true), tools::mean(nees)};
}

TEST(InputNoise, MakesTheMatchedJTurnMoreAccurateAndConsistent) {
  const Figures with = runJTurn(true);
  const Figures without = runJTurn(false);
  std::printf(
      "matched J-turn, MLP-RAEKF, seed 1: r RMSE %.3e -> %.3e rad/s, mean NEES %.1f -> %.1f\n",
      without.r_rmse, with.r_rmse, without.mean_nees, with.mean_nees);
  EXPECT_LT(with.r_rmse, 0.9 * without.r_rmse);
  EXPECT_LT(with.mean_nees, 0.5 * without.mean_nees);
}

}  // namespace
