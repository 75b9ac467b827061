// The estimator tunables that every command line takes (vse-estimate, vse-eval, vse-firmware):
// --adapt-noise both|q|r, --input-noise SD_DELTA,SD_AX, --q-form full|diagonal and
// --stiffness-uncertainty S. Each tool parses them into TunableOptions and applies them over the
// preset it builds, so all three take the same words and refuse the same values; a vehicle
// profile's [filter] section takes the same values under key names (adapt_noise, ...).
// Host-side: the estimator core does not include it. It keeps the words given as the canonical
// literals, so it allocates nothing either.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "vse/estimator/config.hpp"
#include "vse/estimator/input_noise_text.hpp"

namespace vse::estimator {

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
