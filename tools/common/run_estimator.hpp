// Runs one estimator technique over a sensor log: the loop vse-estimate, the tests and the
// evaluation share.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sensor_log.hpp"
#include "vse/estimator/techniques.hpp"

namespace vse::tools {

struct EstimateRow {
  double t = 0.0;
  double x[5] = {};      // vx, vy, r, fxf, fxr (SI)
  double beta = 0.0;     // rad
  double sd[5] = {};     // one-sigma of x
  double sd_beta = 0.0;  // one-sigma of beta, rad (infinite at standstill)
  double nis = 0.0;
  double nees = 0.0;  // against the truth, if runFilter was given one (5 dof)
  double q[5] = {};   // diagonal of Q after the step (per step, SI^2): Q0 or as adapted
  double r[3] = {};   // diagonal of R after the step (SI^2)
  std::uint32_t faults = 0;
  std::uint8_t fused = 0;
  std::uint8_t rejected = 0;
  std::uint32_t reset_count = 0;
};

// Mean sample period of the log, s (0 if it has fewer than two rows).
inline double meanPeriod(const SensorLog& log) {
  if (log.rows.size() < 2) return 0.0;
  return (log.rows.back().t - log.rows.front().t) / static_cast<double>(log.rows.size() - 1);
}

// Median interval between consecutive rows, s (0 if it has fewer than two rows).
inline double medianPeriod(const SensorLog& log) {
  if (log.rows.size() < 2) return 0.0;
  std::vector<double> intervals;
  intervals.reserve(log.rows.size() - 1);
  for (std::size_t k = 1; k < log.rows.size(); ++k) {
    intervals.push_back(log.rows[k].t - log.rows[k - 1].t);
  }
  const auto mid = intervals.begin() + static_cast<std::ptrdiff_t>(intervals.size() / 2);
  std::nth_element(intervals.begin(), mid, intervals.end());
  return *mid;
}

// Predict-only steps taken before a row that comes 1.5 steps or more after the one before it
// (rows the logger dropped): one for each step missed, with the previous row's inputs and no
// measurement, so that the filter's clock stays the log's, as the firmware's periodic loop keeps
// stepping when frames stop. At most kMaxGapFillSteps: a longer gap is a pause in the
// recording, not a dropped sample, and the filter's clock then falls behind the log's.
inline constexpr std::size_t kMaxGapFillSteps = 1000;
// Steps the log missed before a row `interval` after the one before it (0 or less: none).
inline double missedSteps(double interval, double dt) {
  return std::round(interval / dt) - 1.0;
}
inline std::size_t gapFillSteps(double interval, double dt) {
  const double missed = missedSteps(interval, dt);
  if (!(missed >= 1.0)) return 0;
  return missed >= static_cast<double>(kMaxGapFillSteps) ? kMaxGapFillSteps
                                                         : static_cast<std::size_t>(missed);
}

// How a log's rows depart from a step of dt. `row`s are 0-based, of the row after the interval.
struct SamplingReport {
  std::size_t gaps = 0;        // intervals stepped through with predict-only steps
  std::size_t fill_steps = 0;  // all of them
  double longest_gap = 0.0;    // s
  std::size_t longest_gap_row = 0;
  std::size_t cut_short = 0;  // gaps longer than kMaxGapFillSteps allow
  std::size_t first_cut_short_row = 0;
  std::size_t close = 0;  // intervals under dt / 1.5: the filter still steps once a row at dt
  double closest = 0.0;   // s
  std::size_t closest_row = 0;
};
inline SamplingReport samplingReport(const SensorLog& log, double dt) {
  SamplingReport r;
  for (std::size_t k = 1; k < log.rows.size(); ++k) {
    const double interval = log.rows[k].t - log.rows[k - 1].t;
    const std::size_t fill = gapFillSteps(interval, dt);
    if (fill > 0) {
      ++r.gaps;
      r.fill_steps += fill;
      if (interval > r.longest_gap) {
        r.longest_gap = interval;
        r.longest_gap_row = k;
      }
      if (missedSteps(interval, dt) > static_cast<double>(fill) && r.cut_short++ == 0) {
        r.first_cut_short_row = k;
      }
    }
    if (interval * 1.5 < dt && (r.close++ == 0 || interval < r.closest)) {
      r.closest = interval;
      r.closest_row = k;
    }
  }
  return r;
}

// The step period vse-estimate takes from a log: its mean interval, or its median interval if an
// interval is 1.5 mean intervals or more (dropped rows, which the filter steps through, would
// lengthen the mean; a regular log keeps the mean, to the bit).
inline double inferredPeriod(const SensorLog& log) {
  const double mean = meanPeriod(log);
  return mean > 0.0 && samplingReport(log, mean).gaps > 0 ? medianPeriod(log) : mean;
}

// The configured x0 with Vx replaced by the log's first Vx sample, if it has one.
inline estimator::FilterConfig withInitialSpeed(estimator::FilterConfig config,
                                                const SensorLog& log) {
  for (const SensorRow& row : log.rows) {
    if ((row.present & 1u) != 0 && std::isfinite(row.meas[0])) {
      config.x0[0] = row.meas[0];
      break;
    }
  }
  return config;
}

// One truth state per log row (vx, vy, r, fxf, fxr), for the NEES.
using TruthStates = std::vector<std::array<double, 5>>;

template <typename Filter>
std::vector<EstimateRow> runFilter(const SensorLog& log, const estimator::FilterConfig& config,
                                   const TruthStates* truth = nullptr) {
  using T = typename Filter::Scalar;
  Filter filter(config);
  std::vector<EstimateRow> out;
  out.reserve(log.rows.size());
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    const SensorRow& row = log.rows[k];
    if (k > 0) {
      const SensorRow& before = log.rows[k - 1];
      const typename Filter::Input held(static_cast<T>(before.delta), static_cast<T>(before.ax));
      for (std::size_t n = gapFillSteps(row.t - before.t, config.dt); n > 0; --n) {
        filter.step(held, typename Filter::Measurement{});
      }
    }
    const typename Filter::Input u(static_cast<T>(row.delta), static_cast<T>(row.ax));
    typename Filter::Measurement y;
    for (int i = 0; i < 3; ++i) y.value(i) = static_cast<T>(row.meas[i]);
    y.present = static_cast<std::uint8_t>(row.present);
    const auto& status = filter.step(u, y);
    EstimateRow e;
    e.t = row.t;
    const auto x = filter.state();
    for (int i = 0; i < 5; ++i) {
      e.x[i] = static_cast<double>(x(i));
      e.sd[i] = static_cast<double>(filter.standardDeviation(i));
    }
    e.beta = static_cast<double>(filter.sideslip());
    e.sd_beta = static_cast<double>(filter.sideslipStandardDeviation());
    if (truth != nullptr) {
      const std::array<double, 5>& xt = (*truth)[out.size()];
      Eigen::Matrix<double, 5, 1> err;
      for (int i = 0; i < 5; ++i) err(i) = e.x[i] - xt[static_cast<std::size_t>(i)];
      const Eigen::Matrix<double, 5, 5> P = filter.covariance().template cast<double>();
      e.nees = err.dot(P.ldlt().solve(err));
    }
    const auto Q = filter.processNoise();
    const auto& R = filter.measurementNoise();
    for (int i = 0; i < 5; ++i) e.q[i] = static_cast<double>(Q(i, i));
    for (int i = 0; i < 3; ++i) e.r[i] = static_cast<double>(R(i, i));
    e.nis = static_cast<double>(status.nis);
    e.faults = status.faults;
    e.fused = status.fused;
    e.rejected = status.rejected;
    e.reset_count = status.reset_count;
    out.push_back(e);
  }
  return out;
}

// One estimated quantity per row, as a series for metrics.hpp: the sideslip, or state i.
inline std::vector<double> sideslipSeries(const std::vector<EstimateRow>& rows) {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const EstimateRow& e : rows) out.push_back(e.beta);
  return out;
}
inline std::vector<double> stateSeries(const std::vector<EstimateRow>& rows, int i) {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const EstimateRow& e : rows) out.push_back(e.x[i]);
  return out;
}

// Runtime selection of technique and scalar type.
inline std::vector<EstimateRow> runTechnique(estimator::Technique technique, bool single_precision,
                                             const SensorLog& log,
                                             const estimator::FilterConfig& config,
                                             const TruthStates* truth = nullptr) {
  auto run = [&]<typename Filter>() { return runFilter<Filter>(log, config, truth); };
  if (single_precision) return estimator::withTechnique<float>(technique, run);
  return estimator::withTechnique<double>(technique, run);
}

}  // namespace vse::tools
