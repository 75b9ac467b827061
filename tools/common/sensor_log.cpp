#include "sensor_log.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string_view>

namespace vse::tools {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// Empty cell: NaN and false in `present`. Otherwise the whole cell must be a number.
bool parseCell(std::string_view cell, double& value, bool& present) {
  if (cell.empty()) {
    value = std::numeric_limits<double>::quiet_NaN();
    present = false;
    return true;
  }
  present = true;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  return ec == std::errc() && end == cell.data() + cell.size();
}

}  // namespace

int SensorLog::extraColumn(const std::string& name) const {
  for (std::size_t i = 0; i < extra_columns.size(); ++i) {
    if (extra_columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<double> SensorLog::extraSeries(const std::string& name) const {
  const int col = extraColumn(name);
  std::vector<double> out;
  if (col < 0) return out;
  out.reserve(rows.size());
  for (const SensorRow& row : rows) out.push_back(row.extra[static_cast<std::size_t>(col)]);
  return out;
}

bool parseSensorLog(const std::string& text, SensorLog& log, ParseError& error) {
  static constexpr std::string_view kRequired[] = {"t", "delta", "ax", "vx", "r", "ay"};
  log = SensorLog{};
  std::string_view rest(text);
  std::size_t line_no = 0;
  int column_of[6] = {-1, -1, -1, -1, -1, -1};
  std::vector<int> extra_index;  // cell index of each extra column
  std::size_t columns = 0;
  bool have_header = false;
  double previous_t = 0.0;
  while (!rest.empty()) {
    ++line_no;
    const std::size_t eol = rest.find('\n');
    const std::string_view line = trim(rest.substr(0, eol));
    rest.remove_prefix(eol == std::string_view::npos ? rest.size() : eol + 1);
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> cells = splitCells(line);
    if (!have_header) {
      have_header = true;
      columns = cells.size();
      for (std::size_t c = 0; c < cells.size(); ++c) {
        bool known = false;
        for (int k = 0; k < 6; ++k) {
          if (cells[c] == kRequired[k]) {
            if (column_of[k] >= 0) {
              error = {line_no, "column '" + std::string(cells[c]) + "' appears twice"};
              return false;
            }
            column_of[k] = static_cast<int>(c);
            known = true;
          }
        }
        if (!known) {
          log.extra_columns.emplace_back(cells[c]);
          extra_index.push_back(static_cast<int>(c));
        }
      }
      for (int k = 0; k < 6; ++k) {
        if (column_of[k] < 0) {
          error = {line_no, "header lacks column '" + std::string(kRequired[k]) +
                                "' (expected t,delta,ax,vx,r,ay)"};
          return false;
        }
      }
      continue;
    }
    if (cells.size() != columns) {
      error = {line_no, "expected " + std::to_string(columns) + " cells, found " +
                            std::to_string(cells.size())};
      return false;
    }
    SensorRow row;
    double values[6];
    bool present[6];
    for (int k = 0; k < 6; ++k) {
      if (!parseCell(cells[static_cast<std::size_t>(column_of[k])], values[k], present[k])) {
        error = {line_no, "column '" + std::string(kRequired[k]) + "': '" +
                              std::string(cells[static_cast<std::size_t>(column_of[k])]) +
                              "' is not a number"};
        return false;
      }
    }
    if (!present[0] || !std::isfinite(values[0])) {
      error = {line_no, "column 't' must hold a finite time"};
      return false;
    }
    if (!log.rows.empty() && !(values[0] > previous_t)) {
      error = {line_no, "time does not increase"};
      return false;
    }
    previous_t = values[0];
    row.t = values[0];
    row.delta = values[1];
    row.ax = values[2];
    for (int i = 0; i < 3; ++i) {
      row.meas[i] = present[3 + i] ? values[3 + i] : 0.0;
      if (present[3 + i]) row.present |= 1u << i;
    }
    row.extra.resize(extra_index.size());
    for (std::size_t e = 0; e < extra_index.size(); ++e) {
      bool p = false;
      if (!parseCell(cells[static_cast<std::size_t>(extra_index[e])], row.extra[e], p)) {
        error = {line_no, "column '" + log.extra_columns[e] + "' is not a number"};
        return false;
      }
    }
    log.rows.push_back(std::move(row));
  }
  if (!have_header) {
    error = {0, "empty input: no header line"};
    return false;
  }
  return true;
}

bool readText(const std::string& path, std::string& text, std::string& error) {
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  return true;
}

}  // namespace vse::tools
