// Tire forces: the Pacejka '89 lateral Magic Formula (eq 5, 8), its slope at zero slip, and
// the axle loads with longitudinal load transfer (eq 9). SI at the interface; the Magic
// Formula's own units (kN, degrees) stay inside this file.
#pragma once

#include <cmath>
#include <numbers>

#include "vse/model/vehicle_params.hpp"

namespace vse::model {

template <typename T>
struct AxleLoads {
  T front;  // N
  T rear;   // N
};

// Eq 9: Fzf = m g lr / L - m ax h / L, Fzr = m g lf / L + m ax h / L. Clamped at zero so that an
// extreme ax cannot produce a negative load (a wheel lift, outside the model).
template <typename T>
AxleLoads<T> axleLoads(const VehicleParams& p, T ax) {
  const T L = T(p.wheelbase());
  const T m = T(p.mass);
  const T transfer = m * ax * T(p.cg_height) / L;
  const T front = m * T(kGravity) * T(p.lr) / L - transfer;
  const T rear = m * T(kGravity) * T(p.lf) / L + transfer;
  return {front > T(0) ? front : T(0), rear > T(0) ? rear : T(0)};
}

// Magic Formula coefficients of one tire at vertical load fz_kn (kN), eq 8.
struct MagicFormulaCoefficients {
  double B, C, D, E;  // D in N, B per degree
};

inline MagicFormulaCoefficients magicFormulaCoefficients(const PacejkaLateral& a, double mu,
                                                         double fz_kn) {
  const double C = a.a0;
  const double D = mu * (a.a1 * fz_kn * fz_kn + a.a2 * fz_kn);
  const double BCD = a.a3 * std::sin(2.0 * std::atan(fz_kn / a.a4));
  const double E = a.a6 * fz_kn + a.a7;
  const double B = (C * D != 0.0) ? BCD / (C * D) : 0.0;
  return {B, C, D, E};
}

// Lateral force of one tire, N, for slip angle alpha (rad) and vertical load fz (N), eq 5.
inline double magicFormulaLateralForce(const PacejkaLateral& a, double mu, double alpha_rad,
                                       double fz_n) {
  if (fz_n <= 0.0) return 0.0;
  const MagicFormulaCoefficients c = magicFormulaCoefficients(a, mu, fz_n / 1000.0);
  const double x = alpha_rad * 180.0 / std::numbers::pi;  // the formula's slip is in degrees
  const double bx = c.B * x;
  return c.D * std::sin(c.C * std::atan(bx - c.E * (bx - std::atan(bx))));
}

// Peak force of one tire, N (the Magic Formula's D): the radius of its friction circle.
inline double magicFormulaPeakForce(const PacejkaLateral& a, double mu, double fz_n) {
  if (fz_n <= 0.0) return 0.0;
  const double fz_kn = fz_n / 1000.0;
  return mu * (a.a1 * fz_kn * fz_kn + a.a2 * fz_kn);
}

// Cornering stiffness of a whole axle, N/rad, at axle load fz_axle (N).
// kMagicFormulaSlope: n * BCD(Fz/n) converted from N/deg to N/rad, where
// BCD = a3 sin(2 atan(Fz/a4)) = a3 * 2q / (1 + q^2) with q = Fz / a4 (no trig needed). BCD does
// not depend on mu (D carries mu, B divides it out), so neither does the stiffness.
template <typename T>
T axleCorneringStiffness(const VehicleParams& p, T fz_axle, bool front) {
  if (p.stiffness_source == StiffnessSource::kLoadProportional) {
    return T(front ? p.front_stiffness_per_load : p.rear_stiffness_per_load) * fz_axle;
  }
  const T n = T(p.tires_per_axle);
  const T q = fz_axle / (n * T(1000.0 * p.tire_lateral.a4));
  const T bcd_per_deg = T(p.tire_lateral.a3) * T(2) * q / (T(1) + q * q);
  return n * bcd_per_deg * T(180.0 / std::numbers::pi);
}

// d(axleCorneringStiffness)/d(fz_axle), N/rad per N, for one axle: how the stiffness follows
// the load transfer of eq 9 (the model's input Jacobian, single_track_model.hpp). For the Magic
// Formula slope, d/dq [2q / (1 + q^2)] = 2 (1 - q^2) / (1 + q^2)^2 with q = Fz / (n 1000 a4).
// The constants are converted to T once: it runs every step, and a double expression there
// would be software arithmetic on a single-precision FPU (the Cortex-M4F, docs/targets.md).
template <typename T>
class CorneringStiffnessLoadSlope {
 public:
  CorneringStiffnessLoadSlope(const VehicleParams& p, bool front)
      : proportional_(p.stiffness_source == StiffnessSource::kLoadProportional),
        per_load_(T(front ? p.front_stiffness_per_load : p.rear_stiffness_per_load)),
        inv_q_(T(1.0 / (p.tires_per_axle * 1000.0 * p.tire_lateral.a4))),
        scale_(
            T(2.0 * p.tire_lateral.a3 * 180.0 / std::numbers::pi / (1000.0 * p.tire_lateral.a4))) {}

  T operator()(const T& fz_axle) const {
    if (proportional_) return per_load_;
    const T q = fz_axle * inv_q_;
    const T q2 = q * q;
    return scale_ * (T(1) - q2) / ((T(1) + q2) * (T(1) + q2));
  }

 private:
  bool proportional_;
  T per_load_;  // N/rad per N
  T inv_q_;     // 1/N
  T scale_;     // N/rad per N
};

}  // namespace vse::model
