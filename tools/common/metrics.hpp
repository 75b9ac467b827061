// Accuracy and consistency metrics of the evaluation (vse-eval), kept apart so that they can be
// tested on hand-computed cases (tests/metrics_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace vse::tools {

// Root mean square of (estimate - truth), eq 69.
inline double rmse(const std::vector<double>& estimate, const std::vector<double>& truth) {
  if (estimate.empty() || estimate.size() != truth.size())
    return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const double d = estimate[i] - truth[i];
    s += d * d;
  }
  return std::sqrt(s / static_cast<double>(estimate.size()));
}

inline double maxAbsError(const std::vector<double>& estimate, const std::vector<double>& truth) {
  double m = 0.0;
  for (std::size_t i = 0; i < estimate.size() && i < truth.size(); ++i) {
    m = std::max(m, std::abs(estimate[i] - truth[i]));
  }
  return m;
}

inline double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Sample standard deviation (n - 1); 0 for fewer than two values.
inline double standardDeviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Time to converge: the first sample time after which |estimate - truth| stays within
// `tolerance` to the end of the run; NaN if it never settles.
inline double timeToConverge(const std::vector<double>& t, const std::vector<double>& estimate,
                             const std::vector<double>& truth, double tolerance) {
  std::size_t last_out = t.size();  // index of the last sample outside the band
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!(std::abs(estimate[i] - truth[i]) <= tolerance)) last_out = i;
  }
  if (last_out == t.size()) return t.empty() ? std::numeric_limits<double>::quiet_NaN() : t.front();
  if (last_out + 1 >= t.size()) return std::numeric_limits<double>::quiet_NaN();
  return t[last_out + 1];
}

// Means of a quantity by bins of a key: bin 0 holds keys below edges[0], bin i keys in
// [edges[i-1], edges[i]), the last keys from edges.back() on. Sums and counts, so that runs can
// be pooled by adding them (vse-eval's sideslip NEES by the grip used).
class BinnedMeans {
 public:
  explicit BinnedMeans(std::vector<double> edges)
      : edges_(std::move(edges)), sum_(edges_.size() + 1, 0.0), count_(edges_.size() + 1, 0) {}

  void add(double key, double value) {
    const auto bin = static_cast<std::size_t>(std::upper_bound(edges_.begin(), edges_.end(), key) -
                                              edges_.begin());
    sum_[bin] += value;
    ++count_[bin];
  }
  void add(const BinnedMeans& other) {  // other has the same edges
    for (std::size_t i = 0; i < sum_.size() && i < other.sum_.size(); ++i) {
      sum_[i] += other.sum_[i];
      count_[i] += other.count_[i];
    }
  }

  std::size_t bins() const { return sum_.size(); }
  std::size_t count(std::size_t bin) const { return count_[bin]; }
  std::size_t total() const {
    std::size_t n = 0;
    for (std::size_t c : count_) n += c;
    return n;
  }
  // NaN for an empty bin.
  double mean(std::size_t bin) const {
    return count_[bin] == 0 ? std::numeric_limits<double>::quiet_NaN()
                            : sum_[bin] / static_cast<double>(count_[bin]);
  }
  // Over every bin; NaN when empty.
  double overallMean() const {
    double s = 0.0;
    for (double v : sum_) s += v;
    return total() == 0 ? std::numeric_limits<double>::quiet_NaN()
                        : s / static_cast<double>(total());
  }
  const std::vector<double>& edges() const { return edges_; }

 private:
  std::vector<double> edges_;
  std::vector<double> sum_;
  std::vector<std::size_t> count_;
};

// Sensitivity index SI = (P / O) dO/dP (eq 70) by central difference with a relative step.
inline double sensitivityIndex(const std::function<double(double)>& output, double parameter,
                               double relative_step = 0.01) {
  const double h = relative_step * parameter;
  const double o = output(parameter);
  const double derivative = (output(parameter + h) - output(parameter - h)) / (2.0 * h);
  return parameter / o * derivative;
}

}  // namespace vse::tools
