// The truth model used to simulate a car: the same rigid-body single-track equations as the
// estimator (eq 1-4, 14), but with Pacejka '89 Magic Formula lateral tires (eq 5, 8) at the
// loads of eq 9, friction mu scaling D, and a friction circle limiting the combined force of each
// axle. Integrated with classical RK4 at a fine step (1 ms by default). Double precision only:
// it is a simulator, not firmware.
//
// Longitudinal forces are prescribed from the ax input (the driver's demand): the total
// m * ax is split between the axles, `drive_front_share` of it to the front when ax > 0 and
// `brake_front_share` when ax < 0, then limited by the friction circle. Load transfer (eq 9)
// uses the demanded ax, which avoids an algebraic loop through the forces.
//
// Slip angles use the exact kinematic form alpha_f = delta - atan((Vy + lf r) / Vx),
// alpha_r = -atan((Vy - lr r) / Vx); the model is meant for Vx well above 1 m/s.
#pragma once

#include <algorithm>
#include <cmath>

#include "vse/model/tire.hpp"
#include "vse/model/vehicle_params.hpp"

namespace vse::model {

struct TruthOptions {
  double drive_front_share = 0.6;   // share of a positive longitudinal force on the front axle
  double brake_front_share = 0.65;  // share of a braking force on the front axle
  bool friction_circle = true;
  double min_speed = 1.0;  // m/s: slip angles divide by max(Vx, this)
};

struct TruthState {
  double vx = 30.0;  // m/s
  double vy = 0.0;   // m/s
  double r = 0.0;    // rad/s
};

struct TruthForces {
  double fxf, fxr, fyf, fyr;  // axle forces in the wheel frame, N
  double fzf, fzr;            // axle loads, N
  double ax, ay;              // body accelerations an accelerometer at the CG reads, m/s^2
};

class TruthModel {
 public:
  explicit TruthModel(const VehicleParams& vehicle, const TruthOptions& options = TruthOptions{})
      : p_(vehicle), o_(options) {}

  const VehicleParams& vehicle() const { return p_; }

  TruthForces forces(const TruthState& s, double delta, double ax_demand) const {
    TruthForces f{};
    const AxleLoads<double> fz = axleLoads<double>(p_, ax_demand);
    f.fzf = fz.front;
    f.fzr = fz.rear;
    const double n = p_.tires_per_axle;
    const double fmax_f = n * magicFormulaPeakForce(p_.tire_lateral, p_.mu, fz.front / n);
    const double fmax_r = n * magicFormulaPeakForce(p_.tire_lateral, p_.mu, fz.rear / n);

    const double fx_total = p_.mass * ax_demand;
    const double front_share = ax_demand >= 0.0 ? o_.drive_front_share : o_.brake_front_share;
    f.fxf = fx_total * front_share;
    f.fxr = fx_total * (1.0 - front_share);

    const double vx = std::max(s.vx, o_.min_speed);
    const double alpha_f = delta - std::atan((s.vy + p_.lf * s.r) / vx);
    const double alpha_r = -std::atan((s.vy - p_.lr * s.r) / vx);
    f.fyf = n * magicFormulaLateralForce(p_.tire_lateral, p_.mu, alpha_f, fz.front / n);
    f.fyr = n * magicFormulaLateralForce(p_.tire_lateral, p_.mu, alpha_r, fz.rear / n);

    if (o_.friction_circle) {
      limitToCircle(f.fxf, f.fyf, fmax_f);
      limitToCircle(f.fxr, f.fyr, fmax_r);
    }
    const double sd = std::sin(delta), cd = std::cos(delta);
    f.ax = (f.fxf * cd + f.fxr - f.fyf * sd) / p_.mass;
    f.ay = (f.fxf * sd + f.fyf * cd + f.fyr) / p_.mass;
    return f;
  }

  // Rigid-body equations (eq 14 with the truth forces).
  TruthState derivative(const TruthState& s, double delta, double ax_demand) const {
    const TruthForces f = forces(s, delta, ax_demand);
    const double sd = std::sin(delta), cd = std::cos(delta);
    TruthState d;
    d.vx = s.vy * s.r + f.ax;
    d.vy = -s.vx * s.r + f.ay;
    d.r = (p_.lf * (f.fyf * cd + f.fxf * sd) - p_.lr * f.fyr) / p_.yaw_inertia;
    return d;
  }

  // One RK4 step with the inputs held constant over dt.
  TruthState step(const TruthState& s, double delta, double ax_demand, double dt) const {
    const TruthState k1 = derivative(s, delta, ax_demand);
    const TruthState k2 = derivative(add(s, k1, dt / 2), delta, ax_demand);
    const TruthState k3 = derivative(add(s, k2, dt / 2), delta, ax_demand);
    const TruthState k4 = derivative(add(s, k3, dt), delta, ax_demand);
    TruthState out;
    out.vx = s.vx + dt / 6.0 * (k1.vx + 2.0 * k2.vx + 2.0 * k3.vx + k4.vx);
    out.vy = s.vy + dt / 6.0 * (k1.vy + 2.0 * k2.vy + 2.0 * k3.vy + k4.vy);
    out.r = s.r + dt / 6.0 * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
    return out;
  }

 private:
  static TruthState add(const TruthState& s, const TruthState& d, double h) {
    return {s.vx + h * d.vx, s.vy + h * d.vy, s.r + h * d.r};
  }

  // Longitudinal force first (it is the demand), lateral force gets what the circle leaves.
  static void limitToCircle(double& fx, double& fy, double fmax) {
    fx = std::clamp(fx, -fmax, fmax);
    const double fy_max = std::sqrt(std::max(0.0, fmax * fmax - fx * fx));
    fy = std::clamp(fy, -fy_max, fy_max);
  }

  VehicleParams p_;
  TruthOptions o_;
};

}  // namespace vse::model
