// Parses a vehicle description in `key = value` text (one per line, `#` starts a comment) into
// VehicleParams. Heap-free and I/O-free: the caller reads the file and owns the text.
//
// Keys (SI units):
//   mass (kg), yaw_inertia (kg m^2), lf (m), lr (m), cg_height (m)          required
//   mu, steering_ratio, tires_per_axle                                      optional
//   cf, cr: axle cornering stiffness at static load, N/rad (both or neither). The estimator
//           scales them with the axle load (load transfer).
//   a0..a7: Pacejka '89 lateral coefficients (Fz in kN, slip in degrees). Without cf/cr the
//           estimator's stiffness is this tire's slope at zero slip.
//   b0..b8: Pacejka '89 longitudinal coefficients (kept, not evaluated).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "vse/model/vehicle_params.hpp"

namespace vse::model {

enum class VehicleFileError : std::uint8_t {
  kNone,
  kSyntax,  // no '=' or an empty key or value
  kUnknownKey,
  kBadNumber,
  kOutOfRange,  // not finite, or outside the key's physical range
  kDuplicateKey,
  kMissingKey,           // a required key is absent (line = 0)
  kIncompleteStiffness,  // cf without cr or the other way round (line = 0)
};

struct VehicleFileResult {
  VehicleFileError error = VehicleFileError::kNone;
  int line = 0;          // 1-based line of the error, 0 for whole-file errors
  std::string_view key;  // the key concerned (points into the parsed text or a static name)
  bool ok() const { return error == VehicleFileError::kNone; }
};

inline const char* describe(VehicleFileError e) {
  switch (e) {
    case VehicleFileError::kNone:
      return "ok";
    case VehicleFileError::kSyntax:
      return "expected 'key = value'";
    case VehicleFileError::kUnknownKey:
      return "unknown key";
    case VehicleFileError::kBadNumber:
      return "not a number";
    case VehicleFileError::kOutOfRange:
      return "value out of range";
    case VehicleFileError::kDuplicateKey:
      return "key given twice";
    case VehicleFileError::kMissingKey:
      return "missing required key";
    case VehicleFileError::kIncompleteStiffness:
      return "cf and cr must be given together";
  }
  return "?";
}

namespace detail {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

struct KeySpec {
  std::string_view name;
  double min, max;  // accepted range, inclusive
  bool required;
};

// Index order is used by parseVehicleFile's assignment switch.
inline constexpr KeySpec kKeys[] = {
    {"mass", 1.0, 1e6, true},
    {"yaw_inertia", 1.0, 1e8, true},
    {"lf", 0.01, 20.0, true},
    {"lr", 0.01, 20.0, true},
    {"cg_height", 0.0, 10.0, true},
    {"mu", 0.01, 2.0, false},
    {"steering_ratio", 1.0, 100.0, false},
    {"tires_per_axle", 1.0, 8.0, false},
    {"cf", 1.0, 1e8, false},
    {"cr", 1.0, 1e8, false},
    {"a0", -1e6, 1e6, false},
    {"a1", -1e6, 1e6, false},
    {"a2", -1e6, 1e6, false},
    {"a3", -1e6, 1e6, false},
    {"a4", 1e-6, 1e6, false},
    {"a5", -1e6, 1e6, false},
    {"a6", -1e6, 1e6, false},
    {"a7", -1e6, 1e6, false},
    {"b0", -1e6, 1e6, false},
    {"b1", -1e6, 1e6, false},
    {"b2", -1e6, 1e6, false},
    {"b3", -1e6, 1e6, false},
    {"b4", -1e6, 1e6, false},
    {"b5", -1e6, 1e6, false},
    {"b6", -1e6, 1e6, false},
    {"b7", -1e6, 1e6, false},
    {"b8", -1e6, 1e6, false},
};
inline constexpr int kKeyCount = sizeof(kKeys) / sizeof(kKeys[0]);

inline void assign(VehicleParams& p, int index, double v, double& cf, double& cr) {
  double* const lateral[] = {&p.tire_lateral.a0, &p.tire_lateral.a1, &p.tire_lateral.a2,
                             &p.tire_lateral.a3, &p.tire_lateral.a4, &p.tire_lateral.a5,
                             &p.tire_lateral.a6, &p.tire_lateral.a7};
  double* const longitudinal[] = {
      &p.tire_longitudinal.b0, &p.tire_longitudinal.b1, &p.tire_longitudinal.b2,
      &p.tire_longitudinal.b3, &p.tire_longitudinal.b4, &p.tire_longitudinal.b5,
      &p.tire_longitudinal.b6, &p.tire_longitudinal.b7, &p.tire_longitudinal.b8};
  switch (index) {
    case 0:
      p.mass = v;
      break;
    case 1:
      p.yaw_inertia = v;
      break;
    case 2:
      p.lf = v;
      break;
    case 3:
      p.lr = v;
      break;
    case 4:
      p.cg_height = v;
      break;
    case 5:
      p.mu = v;
      break;
    case 6:
      p.steering_ratio = v;
      break;
    case 7:
      p.tires_per_axle = static_cast<int>(v);
      break;
    case 8:
      cf = v;
      break;
    case 9:
      cr = v;
      break;
    default:
      if (index < 18) {
        *lateral[index - 10] = v;
      } else {
        *longitudinal[index - 18] = v;
      }
  }
}

}  // namespace detail

// Parses `text` over the defaults in `out` (the paper's car unless the caller says otherwise).
// On error `out` may be partly written.
inline VehicleFileResult parseVehicleFile(std::string_view text, VehicleParams& out) {
  using detail::kKeyCount;
  using detail::kKeys;
  bool seen[kKeyCount] = {};
  double cf = 0.0, cr = 0.0;
  int line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const std::size_t eol = text.find('\n');
    std::string_view line = text.substr(0, eol);
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    line = detail::trim(line);
    if (line.empty()) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) return {VehicleFileError::kSyntax, line_no, line};
    const std::string_view key = detail::trim(line.substr(0, eq));
    const std::string_view value = detail::trim(line.substr(eq + 1));
    if (key.empty() || value.empty()) return {VehicleFileError::kSyntax, line_no, key};
    int index = -1;
    for (int i = 0; i < kKeyCount; ++i) {
      if (kKeys[i].name == key) index = i;
    }
    if (index < 0) return {VehicleFileError::kUnknownKey, line_no, key};
    if (seen[index]) return {VehicleFileError::kDuplicateKey, line_no, key};
    seen[index] = true;
    double v = 0.0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || end != value.data() + value.size()) {
      return {VehicleFileError::kBadNumber, line_no, key};
    }
    if (!std::isfinite(v) || v < kKeys[index].min || v > kKeys[index].max) {
      return {VehicleFileError::kOutOfRange, line_no, key};
    }
    detail::assign(out, index, v, cf, cr);
  }
  for (int i = 0; i < kKeyCount; ++i) {
    if (kKeys[i].required && !seen[i]) return {VehicleFileError::kMissingKey, 0, kKeys[i].name};
  }
  const bool has_cf = seen[8], has_cr = seen[9];
  if (has_cf != has_cr) {
    return {VehicleFileError::kIncompleteStiffness, 0, has_cf ? std::string_view("cr") : "cf"};
  }
  if (has_cf) {
    out.stiffness_source = StiffnessSource::kLoadProportional;
    out.front_stiffness_per_load = cf / out.staticFrontLoad();
    out.rear_stiffness_per_load = cr / out.staticRearLoad();
  } else {
    out.stiffness_source = StiffnessSource::kMagicFormulaSlope;
  }
  return {};
}

}  // namespace vse::model
