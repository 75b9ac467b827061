// The estimator tunables that every command line takes (vse-estimate, vse-eval, vse-firmware):
// --adapt-noise both|q|r, --input-noise SD_DELTA,SD_AX, --q-form full|diagonal,
// --q0 VX,VY,R,FXF,FXR, --r0 VX,R,AY, --stiffness-uncertainty S and --lowest-friction MU. Each tool
// parses them into TunableOptions and applies them over the preset it builds, so all three take the
// same words and refuse the same values; a vehicle profile's [filter] section takes the same values
// under key names (adapt_noise, ...). Host-side: the estimator core does not include it. It keeps
// the words given as the canonical literals, so it allocates nothing either.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

#include "vse/estimator/config.hpp"

namespace vse::estimator {

// The text forms of the numeric tunables (FilterConfig):
// - input_noise, "SD_DELTA,SD_AX": the one-sigma noise of the road-wheel angle (rad) and of ax
//   (m/s^2), each finite and at least zero (zero: that input is taken as exact);
// - q0, "VX,VY,R,FXF,FXR": the diagonal of Q0, variances per 10 ms (FilterConfig::q_period; SI),
//   each at least zero;
// - r0, "VX,R,AY": the diagonal of R0, the speed, yaw-rate and ay sensors' variances (SI), each
//   above zero;
// - stiffness_uncertainty: one fraction from 0 to 1;
// - lowest_friction: one road friction from 0 (the term left out) to 2.

// What the parsers accept, for the tools' error messages.
inline constexpr const char* kInputNoiseForm = "SD_DELTA,SD_AX, two numbers >= 0";
inline constexpr const char* kQ0Form =
    "VX,VY,R,FXF,FXR, five variances per 10 ms >= 0 (m^2/s^2, m^2/s^2, rad^2/s^2, N^2, N^2)";
inline constexpr const char* kR0Form = "VX,R,AY, three variances > 0 (m^2/s^2, rad^2/s^2, m^2/s^4)";
inline constexpr const char* kStiffnessUncertaintyForm = "a fraction from 0 to 1";
inline constexpr const char* kLowestFrictionForm = "a road friction from 0 (off) to 2";

// False, and `out` unchanged, unless `text` is N finite numbers separated by single commas, each
// at least zero, or above zero if `positive`.
template <std::size_t N>
bool parseNumberList(std::string_view text, std::array<double, N>& out, bool positive) {
  std::array<double, N> v{};
  for (std::size_t i = 0; i < N; ++i) {
    const std::size_t comma = text.find(',');
    if ((comma == std::string_view::npos) != (i + 1 == N)) return false;
    const std::string_view part = text.substr(0, comma);
    const char* end = part.data() + part.size();
    const auto [ptr, ec] = std::from_chars(part.data(), end, v[i]);
    if (part.empty() || ec != std::errc{} || ptr != end || !std::isfinite(v[i]) || v[i] < 0.0 ||
        (positive && v[i] == 0.0))
      return false;
    text.remove_prefix(i + 1 == N ? text.size() : comma + 1);
  }
  out = v;
  return true;
}

// False, and `out` unchanged, unless `text` is one number from 0 to `max`.
inline bool parseNumberUpTo(std::string_view text, double max, double& out) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc{} || ptr != end || !(v >= 0.0 && v <= max)) return false;
  out = v;
  return true;
}

// A list of numbers as text, printf %g (six significant digits: "0.0001,0.1"), in a fixed
// buffer: nothing here allocates. The defaults print exactly (R0 "0.0025,1e-05,0.01"), so
// their text parses back to the same doubles.
struct NumberListText {
  char text[96];
  const char* c_str() const { return text; }
};

template <std::size_t N>
NumberListText formatNumberList(const std::array<double, N>& v) {
  NumberListText t{};
  std::size_t used = 0;
  for (std::size_t i = 0; i < N && used < sizeof t.text; ++i) {
    const int n = std::snprintf(t.text + used, sizeof t.text - used, i == 0 ? "%g" : ",%g", v[i]);
    if (n < 0) break;
    used += static_cast<std::size_t>(n);
  }
  return t;
}

struct TunableOptions {
  std::optional<std::string_view> adapted_noise;  // "both", "q" or "r" (setAdaptedNoise)
  std::optional<std::array<double, 2>> input_noise;
  std::optional<std::string_view> q_form;  // "full" or "diagonal" (setQForm)
  std::optional<std::array<double, 5>> q0;
  std::optional<std::array<double, 3>> r0;
  std::optional<double> stiffness_uncertainty;
  std::optional<double> lowest_friction;

  struct Name {
    std::string_view option;  // on a command line
    std::string_view key;     // in a profile's [filter] section
  };
  static constexpr std::array<Name, 7> kNames = {
      {{"--adapt-noise", "adapt_noise"},
       {"--input-noise", "input_noise"},
       {"--q-form", "q_form"},
       {"--q0", "q0"},
       {"--r0", "r0"},
       {"--stiffness-uncertainty", "stiffness_uncertainty"},
       {"--lowest-friction", "lowest_friction"}}};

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
      if (!parseNumberList(value, sd, false)) return kInputNoiseForm;
      input_noise = sd;
    } else if (option == "--q-form") {
      if (!setQForm(value, check)) return kQFormForm;
      q_form = check.diagonal_q ? "diagonal" : "full";
    } else if (option == "--q0") {
      std::array<double, 5> variances{};
      if (!parseNumberList(value, variances, false)) return kQ0Form;
      q0 = variances;
    } else if (option == "--r0") {
      std::array<double, 3> variances{};
      if (!parseNumberList(value, variances, true)) return kR0Form;
      r0 = variances;
    } else if (option == "--stiffness-uncertainty") {
      double s = 0.0;
      if (!parseNumberUpTo(value, 1.0, s)) return kStiffnessUncertaintyForm;
      stiffness_uncertainty = s;
    } else {
      double mu = 0.0;
      if (!parseNumberUpTo(value, 2.0, mu)) return kLowestFrictionForm;
      lowest_friction = mu;
    }
    return nullptr;
  }

  // Calls f(option, value) for each option given, in kNames' order, the value as text: the
  // command line that gives these options again.
  template <typename F>
  void forEachGiven(F&& f) const {
    if (adapted_noise) f("--adapt-noise", adapted_noise->data());  // canonical literals
    if (input_noise) f("--input-noise", formatNumberList(*input_noise).c_str());
    if (q_form) f("--q-form", q_form->data());
    if (q0) f("--q0", formatNumberList(*q0).c_str());
    if (r0) f("--r0", formatNumberList(*r0).c_str());
    if (stiffness_uncertainty)
      f("--stiffness-uncertainty", formatNumberList(std::array{*stiffness_uncertainty}).c_str());
    if (lowest_friction)
      f("--lowest-friction", formatNumberList(std::array{*lowest_friction}).c_str());
  }

  // Over the preset's values: only what was given changes.
  void applyTo(FilterConfig& config) const {
    if (adapted_noise) setAdaptedNoise(*adapted_noise, config);
    if (input_noise) config.input_noise = *input_noise;
    if (q_form) setQForm(*q_form, config);
    if (q0) config.q0 = *q0;
    if (r0) config.r0 = *r0;
    if (stiffness_uncertainty) config.stiffness_uncertainty = *stiffness_uncertainty;
    if (lowest_friction) config.lowest_friction = *lowest_friction;
  }
};

}  // namespace vse::estimator
