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
// extreme ax cannot produce a negative load (a wheel lift, outside the model). The vehicle's
// constants are converted to T once: this runs every estimator step, where a double expression
// would be software arithmetic on a single-precision FPU (the Cortex-M4F, docs/targets.md). The
// operations and their order are those of evaluating the formula in T, so the bits are too.
template <typename T>
class AxleLoadModel {
 public:
  explicit AxleLoadModel(const VehicleParams& p)
      : m_(T(p.mass)),
        h_(T(p.cg_height)),
        l_(T(p.wheelbase())),
        static_front_(m_ * T(kGravity) * T(p.lr) / l_),
        static_rear_(m_ * T(kGravity) * T(p.lf) / l_),
        transfer_per_ax_(T(p.mass * p.cg_height / p.wheelbase())) {}

  AxleLoads<T> operator()(const T& ax) const {
    const T transfer = m_ * ax * h_ / l_;
    const T front = static_front_ - transfer;
    const T rear = static_rear_ + transfer;
    return {front > T(0) ? front : T(0), rear > T(0) ? rear : T(0)};
  }

  // m h / L = dFzr/dax = -dFzf/dax, kg: what an ax change moves (the model's input Jacobian).
  const T& transferPerAx() const { return transfer_per_ax_; }

 private:
  T m_, h_, l_;                   // kg, m, m
  T static_front_, static_rear_;  // N
  T transfer_per_ax_;             // kg
};

template <typename T>
AxleLoads<T> axleLoads(const VehicleParams& p, T ax) {
  return AxleLoadModel<T>(p)(ax);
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

// Cornering stiffness of a whole axle, N/rad, as a function of its load fz (N), and its load
// slope dC/dFz, which carries eq 9's load transfer into the model's input Jacobian
// (single_track_model.hpp). Constants in T once, as for AxleLoadModel.
// kMagicFormulaSlope: n * BCD(Fz/n) converted from N/deg to N/rad, where
// BCD = a3 sin(2 atan(Fz/a4)) = a3 * 2q / (1 + q^2) with q = Fz / (n 1000 a4) (no trig needed),
// and d/dq [2q / (1 + q^2)] = 2 (1 - q^2) / (1 + q^2)^2. BCD does not depend on mu (D carries
// mu, B divides it out), so neither does the stiffness.
template <typename T>
class AxleCorneringStiffness {
 public:
  AxleCorneringStiffness(const VehicleParams& p, bool front)
      : proportional_(p.stiffness_source == StiffnessSource::kLoadProportional),
        per_load_(T(front ? p.front_stiffness_per_load : p.rear_stiffness_per_load)),
        n_(T(p.tires_per_axle)),
        q_load_(n_ * T(1000.0 * p.tire_lateral.a4)),
        a3_(T(p.tire_lateral.a3)),
        inv_q_load_(T(1.0 / (p.tires_per_axle * 1000.0 * p.tire_lateral.a4))),
        slope_scale_(
            T(2.0 * p.tire_lateral.a3 * 180.0 / std::numbers::pi / (1000.0 * p.tire_lateral.a4))) {}

  T operator()(const T& fz_axle) const {
    if (proportional_) return per_load_ * fz_axle;
    const T q = fz_axle / q_load_;
    const T bcd_per_deg = a3_ * T(2) * q / (T(1) + q * q);
    return n_ * bcd_per_deg * T(180.0 / std::numbers::pi);
  }

  T loadSlope(const T& fz_axle) const {
    if (proportional_) return per_load_;
    const T q = fz_axle * inv_q_load_;
    const T q2 = q * q;
    return slope_scale_ * (T(1) - q2) / ((T(1) + q2) * (T(1) + q2));
  }

 private:
  bool proportional_;
  T per_load_;     // N/rad per N
  T n_;            // tires on the axle
  T q_load_;       // N: the axle load at which the stiffness peaks (q = 1)
  T a3_;           // N per degree
  T inv_q_load_;   // 1/N (the slope multiplies, the stiffness divides: each keeps its own bits)
  T slope_scale_;  // N/rad per N
};

}  // namespace vse::model
