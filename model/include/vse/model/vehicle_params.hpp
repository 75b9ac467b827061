// Vehicle and tire parameters: plain data, SI units, with the paper's presets.
#pragma once

#include <numbers>

namespace vse::model {

inline constexpr double kGravity = 9.80665;  // m/s^2

// Pacejka '89 lateral coefficients (paper table 1). The coefficient set takes the per-tire
// vertical load in kN and the slip angle in degrees and returns a force in N (NOTES section 2);
// those conversions happen only inside the tire formula (tire.hpp).
struct PacejkaLateral {
  double a0 = 1.6;
  double a1 = -34.0;
  double a2 = 1250.0;
  double a3 = 2320.0;
  double a4 = 12.8;
  double a5 = 0.0;
  double a6 = -0.0053;
  double a7 = 0.1925;
};

// Pacejka '89 longitudinal coefficients (paper table 1). Kept with the vehicle for
// completeness; the truth model prescribes the longitudinal force from the ax input instead
// (truth_model.hpp), so these are not evaluated.
struct PacejkaLongitudinal {
  double b0 = 1.55, b1 = 0.0, b2 = 1000.0, b3 = 60.0, b4 = 300.0, b5 = 0.17, b6 = 0.0, b7 = 0.0,
         b8 = 0.2;
};

// How the estimator's linear tires get their cornering stiffness (N/rad per axle).
enum class StiffnessSource {
  // Slope at zero slip of the Magic Formula tire at the current axle load (with load
  // transfer). This makes the estimator's tire equal the truth tire for small slip.
  kMagicFormulaSlope,
  // C = coefficient * Fz_axle (the paper's eq 10-12 form: k1 * (k2 - k3 ax)). The paper's
  // literal k1 = 360 belongs here; a user's own cf/cr at static load also land here.
  kLoadProportional,
};

struct VehicleParams {
  double mass = 1420.0;          // kg        (table 3)
  double yaw_inertia = 1660.0;   // kg m^2    (table 3)
  double lf = 1.01;              // m, CG to front axle (table 3)
  double lr = 1.56;              // m, CG to rear axle  (table 3)
  double cg_height = 0.709;      // m         (table 3)
  double mu = 1.0;               // road friction, scales the Magic Formula's D
  double steering_ratio = 16.0;  // handwheel / road-wheel angle (NOTES section 4)
  int tires_per_axle = 2;        // the Pacejka set describes one tire; an axle has two

  PacejkaLateral tire_lateral{};
  PacejkaLongitudinal tire_longitudinal{};

  StiffnessSource stiffness_source = StiffnessSource::kMagicFormulaSlope;
  // For kLoadProportional: axle cornering stiffness per newton of axle load, 1/rad.
  double front_stiffness_per_load = 0.0;
  double rear_stiffness_per_load = 0.0;

  constexpr double wheelbase() const { return lf + lr; }
  // Static axle loads (eq 9 with ax = 0), N.
  constexpr double staticFrontLoad() const { return mass * kGravity * lr / wheelbase(); }
  constexpr double staticRearLoad() const { return mass * kGravity * lf / wheelbase(); }
};

// The paper's car (table 3) and tire (table 1); the estimator's stiffness is the truth tire's
// slope at zero slip, so the two models agree for small slip angles.
constexpr VehicleParams paperVehicle() {
  return VehicleParams{};
}

// The paper's literal tire constants, C = k1 * Fz with k1 = 360 (eq 10-12, section 5). They mix
// kN and degrees with N and radians: the result is 17.45x too stiff (NOTES section 2). Kept so
// that the paper's equations can be run as printed; with it, at 30 m/s the lateral modes are
// about -118 and -158 1/s, beta/delta has the wrong sign, and Euler at 10 ms is barely stable.
constexpr VehicleParams paperLiteralVehicle() {
  VehicleParams p{};
  p.stiffness_source = StiffnessSource::kLoadProportional;
  p.front_stiffness_per_load = 360.0;
  p.rear_stiffness_per_load = 360.0;
  return p;
}

// The dimensionally consistent reading of the paper's k1: (2 a3 / a4) per kN per degree
// converted to per N per radian, about 20.8 1/rad. Linear in load, so 5-44 % stiffer than the
// Magic Formula's true slope at this car's loads (NOTES section 2).
constexpr VehicleParams paperConsistentLinearVehicle() {
  VehicleParams p{};
  const double k1 = 2.0 * p.tire_lateral.a3 / p.tire_lateral.a4 / 1000.0 * 180.0 / std::numbers::pi;
  p.stiffness_source = StiffnessSource::kLoadProportional;
  p.front_stiffness_per_load = k1;
  p.rear_stiffness_per_load = k1;
  return p;
}

}  // namespace vse::model
