// The six techniques of the study, as types and as a runtime enumeration.
#pragma once

#include <cstdint>
#include <string_view>
#include <type_traits>

#include "vse/estimator/config.hpp"
#include "vse/estimator/ekf.hpp"
#include "vse/estimator/noise_adaptation.hpp"
#include "vse/estimator/ukf.hpp"
#include "vse/model/single_track_model.hpp"

namespace vse::estimator {

template <typename T>
using FixedEkf = Ekf<T, model::SingleTrackModel, FixedNoise>;
template <typename T>
using CmRaekf = Ekf<T, model::SingleTrackModel, CovarianceMatching>;  // technique I
template <typename T>
using MlpRaekf = Ekf<T, model::SingleTrackModel, MaximumLikelihood>;  // technique II
template <typename T>
using FixedUkf = Ukf<T, model::SingleTrackModel, FixedNoise>;
template <typename T>
using CmRaukf = Ukf<T, model::SingleTrackModel, CovarianceMatching>;  // technique III
template <typename T>
using MlpRaukf = Ukf<T, model::SingleTrackModel, MaximumLikelihood>;  // technique IV

// The twelve filters' steps are compiled once, in vse_estimator (src/instance.cpp.in, with
// -fno-exceptions -fno-rtti as an ECU builds them), rather than in every file that steps a
// filter. Only step() is instantiated there: it is what is costly to compile, and the other
// members are small inline functions better left to each caller. A translation unit that wants its
// own copies (a bare-metal image built at its own optimisation level) defines
// VSE_ESTIMATOR_IMPLICIT_INSTANCES.
#define VSE_ESTIMATOR_STEP(FilterT, ScalarT, AdaptT)                        \
  template const FilterT<ScalarT, model::SingleTrackModel, AdaptT>::Status& \
  FilterT<ScalarT, model::SingleTrackModel, AdaptT>::step(                  \
      const FilterT<ScalarT, model::SingleTrackModel, AdaptT>::Input&,      \
      const FilterT<ScalarT, model::SingleTrackModel, AdaptT>::Measurement&);
#define VSE_ESTIMATOR_EXTERN_STEP(FilterT, ScalarT, AdaptT) \
  extern VSE_ESTIMATOR_STEP(FilterT, ScalarT, AdaptT)
// The twelve, declared here. firmware/CMakeLists.txt reads this list (one X(...) per line, as
// below) and defines each in its own file.
#define VSE_ESTIMATOR_FOR_EACH_INSTANCE(X) \
  X(Ekf, float, FixedNoise)                \
  X(Ekf, float, CovarianceMatching)        \
  X(Ekf, float, MaximumLikelihood)         \
  X(Ukf, float, FixedNoise)                \
  X(Ukf, float, CovarianceMatching)        \
  X(Ukf, float, MaximumLikelihood)         \
  X(Ekf, double, FixedNoise)               \
  X(Ekf, double, CovarianceMatching)       \
  X(Ekf, double, MaximumLikelihood)        \
  X(Ukf, double, FixedNoise)               \
  X(Ukf, double, CovarianceMatching)       \
  X(Ukf, double, MaximumLikelihood)
#ifndef VSE_ESTIMATOR_IMPLICIT_INSTANCES
VSE_ESTIMATOR_FOR_EACH_INSTANCE(VSE_ESTIMATOR_EXTERN_STEP)
#endif

enum class FilterKind : std::uint8_t { kEkf = 0, kUkf = 1 };
enum class AdaptKind : std::uint8_t { kNone = 0, kCm = 1, kMlp = 2 };

struct Technique {
  FilterKind filter = FilterKind::kEkf;
  AdaptKind adapt = AdaptKind::kMlp;

  // Stable code for logs and the bus: filter * 3 + adapt (0..5).
  constexpr std::uint8_t code() const {
    return static_cast<std::uint8_t>(static_cast<int>(filter) * 3 + static_cast<int>(adapt));
  }
  constexpr std::string_view name() const {
    constexpr std::string_view names[] = {"EKF", "CM-RAEKF", "MLP-RAEKF",
                                          "UKF", "CM-RAUKF", "MLP-RAUKF"};
    return names[code()];
  }
};

// The six techniques in the study's order: EKF, I, II, UKF, III, IV.
inline constexpr Technique kAllTechniques[] = {
    {FilterKind::kEkf, AdaptKind::kNone}, {FilterKind::kEkf, AdaptKind::kCm},
    {FilterKind::kEkf, AdaptKind::kMlp},  {FilterKind::kUkf, AdaptKind::kNone},
    {FilterKind::kUkf, AdaptKind::kCm},   {FilterKind::kUkf, AdaptKind::kMlp}};

// The form of the Q that technique `t` adapts under `config`, for summaries: "none" if it adapts
// no Q (the fixed filters, or R adapted alone), "diagonal" for the MLP-EKF (always) and for CM
// and the MLP-UKF with FilterConfig::diagonal_q, "full" otherwise.
inline const char* adaptedQForm(Technique t, const FilterConfig& config) {
  if (t.adapt == AdaptKind::kNone || !config.adapt_process_noise) return "none";
  const bool diagonal =
      config.diagonal_q || (t.adapt == AdaptKind::kMlp && t.filter == FilterKind::kEkf);
  return diagonal ? "diagonal" : "full";
}

// Calls f.template operator()<FilterType>() for the filter a runtime Technique names, so that
// tools can select a technique at run time while every step stays statically dispatched.
template <typename T, typename F>
decltype(auto) withTechnique(Technique t, F&& f) {
  if (t.filter == FilterKind::kEkf) {
    if (t.adapt == AdaptKind::kNone) return f.template operator()<FixedEkf<T>>();
    if (t.adapt == AdaptKind::kCm) return f.template operator()<CmRaekf<T>>();
    return f.template operator()<MlpRaekf<T>>();
  }
  if (t.adapt == AdaptKind::kNone) return f.template operator()<FixedUkf<T>>();
  if (t.adapt == AdaptKind::kCm) return f.template operator()<CmRaukf<T>>();
  return f.template operator()<MlpRaukf<T>>();
}

// The filter type of a technique known at compile time (a bare-metal build picks one).
template <FilterKind F, AdaptKind A, typename T>
using FilterFor = std::conditional_t<
    F == FilterKind::kEkf,
    std::conditional_t<A == AdaptKind::kNone, FixedEkf<T>,
                       std::conditional_t<A == AdaptKind::kCm, CmRaekf<T>, MlpRaekf<T>>>,
    std::conditional_t<A == AdaptKind::kNone, FixedUkf<T>,
                       std::conditional_t<A == AdaptKind::kCm, CmRaukf<T>, MlpRaukf<T>>>>;

}  // namespace vse::estimator
