// The estimator tunables that every command line takes (vse-estimate, vse-eval, vse-firmware):
// --adapt-noise both|q|r, --input-noise SD_DELTA,SD_AX, --q-form full|diagonal and
// --stiffness-uncertainty S. Each tool parses them into TunableOptions and applies them over the
// preset it builds, so all three take the same words and refuse the same values; a vehicle
// profile's [filter] section takes the same values under key names (adapt_noise, ...).
// Host-side: the estimator core does not include it. It keeps the words given as the canonical
// literals, so it allocates nothing either.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

#include "vse/estimator/config.hpp"

namespace vse::estimator {

// The text forms of FilterConfig::input_noise, "SD_DELTA,SD_AX": the one-sigma noise of the
// road-wheel angle (rad) and of ax (m/s^2), each finite and at least zero (zero: that input is
// taken as exact); and of FilterConfig::stiffness_uncertainty, one fraction from 0 to 1.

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

struct TunableOptions {
  std::optional<std::string_view> adapted_noise;  // "both", "q" or "r" (setAdaptedNoise)
  std::optional<std::array<double, 2>> input_noise;
  std::optional<std::string_view> q_form;  // "full" or "diagonal" (setQForm)
  std::optional<double> stiffness_uncertainty;

  struct Name {
    std::string_view option;  // on a command line
    std::string_view key;     // in a profile's [filter] section
  };
  static constexpr std::array<Name, 4> kNames = {
      {{"--adapt-noise", "adapt_noise"},
       {"--input-noise", "input_noise"},
       {"--q-form", "q_form"},
       {"--stiffness-uncertainty", "stiffness_uncertainty"}}};

  static bool isOption(std::string_view option) {
    for (const Name& n : kNames) {
      if (n.option == option) return true;
    }
    return false;
  }

  // The option a [filter] key stands for; empty if it is none.
  static std::string_view optionOfKey(std::string_view key) {
    for (const Name& n : kNames) {
      if (n.key == key) return n.option;
    }
    return {};
  }

  // Takes `value` for `option` (one isOption accepts). Null if the value is good; otherwise what
  // the option takes, for the tool's message, and nothing is kept.
  const char* parse(std::string_view option, std::string_view value) {
    FilterConfig check;
    if (option == "--adapt-noise") {
      if (!setAdaptedNoise(value, check)) return kAdaptedNoiseForm;
      adapted_noise = adaptedNoise(check);
    } else if (option == "--input-noise") {
      std::array<double, 2> sd{};
      if (!parseInputNoise(value, sd)) return kInputNoiseForm;
      input_noise = sd;
    } else if (option == "--q-form") {
      if (!setQForm(value, check)) return kQFormForm;
      q_form = check.diagonal_q ? "diagonal" : "full";
    } else {
      double s = 0.0;
      if (!parseStiffnessUncertainty(value, s)) return kStiffnessUncertaintyForm;
      stiffness_uncertainty = s;
    }
    return nullptr;
  }

  // Over the preset's values: only what was given changes.
  void applyTo(FilterConfig& config) const {
    if (adapted_noise) setAdaptedNoise(*adapted_noise, config);
    if (input_noise) config.input_noise = *input_noise;
    if (q_form) setQForm(*q_form, config);
    if (stiffness_uncertainty) config.stiffness_uncertainty = *stiffness_uncertainty;
  }
};

}  // namespace vse::estimator
