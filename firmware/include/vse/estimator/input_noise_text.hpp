// The text forms of FilterConfig::input_noise and stiffness_uncertainty, for the command lines
// of vse-estimate, vse-eval and vse-firmware: "SD_DELTA,SD_AX", the one-sigma noise of the
// road-wheel angle (rad) and of ax (m/s^2), each finite and at least zero (zero: that input is
// taken as exact); and one fraction from 0 to 1. Host-side: the estimator core does not include
// it.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

namespace vse::estimator {

// What parseInputNoise accepts, for the tools' error messages.
inline constexpr const char* kInputNoiseForm = "SD_DELTA,SD_AX, two numbers >= 0";

// False, and `out` unchanged, unless `text` is two such numbers separated by one comma.
inline bool parseInputNoise(std::string_view text, std::array<double, 2>& out) {
  const std::size_t comma = text.find(',');
  if (comma == std::string_view::npos) return false;
  std::array<double, 2> v{};
  const std::string_view parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int i = 0; i < 2; ++i) {
    const char* begin = parts[i].data();
    const char* end = begin + parts[i].size();
    const auto [ptr, ec] = std::from_chars(begin, end, v[i]);
    if (ec != std::errc{} || ptr != end || parts[i].empty() || !std::isfinite(v[i]) || v[i] < 0.0)
      return false;
  }
  out = v;
  return true;
}

// What parseStiffnessUncertainty accepts: FilterConfig::stiffness_uncertainty, a fraction.
inline constexpr const char* kStiffnessUncertaintyForm = "a fraction from 0 to 1";

// False, and `out` unchanged, unless `text` is one number from 0 to 1.
inline bool parseStiffnessUncertainty(std::string_view text, double& out) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc{} || ptr != end || !(v >= 0.0 && v <= 1.0)) return false;
  out = v;
  return true;
}

// The same numbers as text, printf %g (six significant digits: "0.0001,0.1"), in a fixed
// buffer: nothing here allocates.
struct InputNoiseText {
  char text[48];
  const char* c_str() const { return text; }
};

inline InputNoiseText formatInputNoise(const std::array<double, 2>& sd) {
  InputNoiseText t{};
  std::snprintf(t.text, sizeof t.text, "%g,%g", sd[0], sd[1]);
  return t;
}

}  // namespace vse::estimator
