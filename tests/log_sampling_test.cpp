// A sensor log with dropped rows is estimated on its own clock (tools/common/run_estimator.hpp):
// the step period is the median interval, and a gap is stepped through with predict-only steps,
// the previous row's inputs held.
#include <gtest/gtest.h>

#include <cstring>

#include "example_log.hpp"
#include "run_estimator.hpp"

namespace {

using namespace vse;

std::vector<tools::EstimateRow> run(const tools::SensorLog& log, double dt,
                                    estimator::Technique t = {}) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.dt = dt;
  return tools::runTechnique(t, false, log, tools::withInitialSpeed(c, log));
}

bool sameBits(const tools::EstimateRow& a, const tools::EstimateRow& b) {
  return std::memcmp(a.x, b.x, sizeof a.x) == 0 && std::memcmp(a.sd, b.sd, sizeof a.sd) == 0 &&
         std::memcmp(&a.beta, &b.beta, sizeof a.beta) == 0;
}

// Dropping a row is the same, to the bit, as keeping it with its inputs held from the row
// before and no measurement: the fill step is the step the firmware's loop takes then.
TEST(LogSampling, ADroppedRowIsAPredictOnlyStepWithTheInputsHeld) {
  const tools::SensorLog full = test::exampleLog();
  const double dt = tools::meanPeriod(full);
  tools::SensorLog held = full, dropped;
  for (std::size_t k = 0; k < full.rows.size(); ++k) {
    const bool drop = k % 10 == 5 || (k >= 400 && k < 403);  // single rows, and a run of three
    if (drop) {
      held.rows[k].delta = held.rows[k - 1].delta;
      held.rows[k].ax = held.rows[k - 1].ax;
      held.rows[k].present = 0;
    } else {
      dropped.rows.push_back(full.rows[k]);
    }
  }
  const tools::SamplingReport report = tools::samplingReport(dropped, dt);
  EXPECT_EQ(report.gaps, 101u);  // 100 single rows (5, 15, ..., 995) and the run
  EXPECT_EQ(report.fill_steps, 103u);
  EXPECT_EQ(report.cut_short, 0u);
  EXPECT_EQ(report.close, 0u);

  for (const estimator::Technique t : estimator::kAllTechniques) {
    const auto a = run(held, dt, t), b = run(dropped, dt, t);
    ASSERT_EQ(b.size(), dropped.rows.size());
    std::size_t j = 0, differing = 0;
    for (std::size_t k = 0; k < a.size() && j < b.size(); ++k) {
      if (a[k].t != b[j].t) continue;
      differing += !sameBits(a[k], b[j]);
      ++j;
    }
    EXPECT_EQ(j, b.size()) << t.name();
    EXPECT_EQ(differing, 0u) << t.name();
  }
}

// The period inferred: the mean, to the bit, for a regular log (the golden files rest on it);
// the median where rows are missing, which would otherwise lengthen the step by a ninth.
TEST(LogSampling, TheStepPeriodIsTheMedianIntervalWhereRowsAreMissing) {
  const tools::SensorLog full = test::exampleLog();
  EXPECT_EQ(tools::inferredPeriod(full), tools::meanPeriod(full));
  tools::SensorLog dropped;
  for (std::size_t k = 0; k < full.rows.size(); ++k) {
    if (k % 10 != 5) dropped.rows.push_back(full.rows[k]);
  }
  EXPECT_GT(tools::meanPeriod(dropped), 0.0111);
  EXPECT_NEAR(tools::inferredPeriod(dropped), 0.01, 1e-12);
}

// A pause far longer than a dropped sample is stepped through only kMaxGapFillSteps far, and
// reported: a damaged time of 1e9 s does not run the filter through 1e11 steps.
TEST(LogSampling, ALongPauseIsSteppedThroughOnlySoFarAndReported) {
  tools::SensorLog log = test::exampleLog();
  log.rows.resize(60);
  for (std::size_t k = 30; k < log.rows.size(); ++k) log.rows[k].t += 1e9;
  const double dt = tools::inferredPeriod(log);
  EXPECT_NEAR(dt, 0.01, 1e-12);
  const tools::SamplingReport report = tools::samplingReport(log, dt);
  EXPECT_EQ(report.gaps, 1u);
  EXPECT_EQ(report.fill_steps, tools::kMaxGapFillSteps);
  EXPECT_EQ(report.cut_short, 1u);
  EXPECT_EQ(report.first_cut_short_row, 30u);
  EXPECT_EQ(report.longest_gap_row, 30u);
  const auto rows = run(log, dt);
  ASSERT_EQ(rows.size(), log.rows.size());
  for (const tools::EstimateRow& e : rows) EXPECT_TRUE(std::isfinite(e.beta));
}

// Rows closer than a step are counted (the filter still steps once a row); each interval is
// judged on its own, so a row 1 ms after another is not a gap before the next.
TEST(LogSampling, RowsCloserThanAStepAreCounted) {
  tools::SensorLog log = test::exampleLog();
  log.rows.resize(50);
  tools::SensorRow extra = log.rows[19];
  extra.t += 0.001;
  log.rows.insert(log.rows.begin() + 20, extra);
  const tools::SamplingReport report = tools::samplingReport(log, 0.01);
  EXPECT_EQ(report.close, 1u);
  EXPECT_EQ(report.closest_row, 20u);
  EXPECT_NEAR(report.closest, 0.001, 1e-9);
  EXPECT_EQ(report.gaps, 0u);
}

}  // namespace
