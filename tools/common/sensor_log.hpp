// The sensor log CSV that vse-estimate reads and vse-sim writes:
//   t,delta,ax,vx,r,ay   (s, road-wheel angle rad, m/s^2, m/s, rad/s, m/s^2; left turn positive)
// Extra columns are allowed and kept by name (truth columns such as beta_true, r_true). An
// empty cell means no sample at that time; any other cell must parse as a number ("nan" and
// "inf" do parse, and the estimator flags them).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace vse::tools {

struct SensorRow {
  double t = 0.0;
  double delta = std::numeric_limits<double>::quiet_NaN();
  double ax = std::numeric_limits<double>::quiet_NaN();
  double meas[3] = {0.0, 0.0, 0.0};  // vx, r, ay
  unsigned present = 0;              // bit i: meas[i] has a sample
  std::vector<double> extra;         // values of SensorLog::extra_columns (NaN if empty)
};

struct SensorLog {
  std::vector<std::string> extra_columns;
  std::vector<SensorRow> rows;

  // Index of an extra column, or -1.
  int extraColumn(const std::string& name) const;
  // The values of an extra column, row by row (empty if the log has no such column).
  std::vector<double> extraSeries(const std::string& name) const;
};

struct ParseError {
  std::size_t line = 0;  // 1-based; 0: not a line-specific error
  std::string message;
};

// Parses the whole text. Returns false and fills `error` on the first malformed line.
bool parseSensorLog(const std::string& text, SensorLog& log, ParseError& error);

// Reads a file ("-" is standard input).
bool readText(const std::string& path, std::string& text, std::string& error);

}  // namespace vse::tools
