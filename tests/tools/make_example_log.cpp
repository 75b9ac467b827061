// Writes the committed example sensor log tests/data/example_sine.csv: a 10 s sinusoidal steer
// at the 0.3 g reference amplitude with acceleration, coasting and braking phases, simulated with
// the Magic Formula truth model (mu 0.8) and ESC-class sensor noise (Vx 0.05 m/s, r 3.2e-3 rad/s,
// ay 0.1 m/s^2, ax 0.05 m/s^2, one sigma), seed 1. It stands in for vse-sim (issue 3) so that the
// estimator has a fixed input now; the golden-output test runs vse-estimate on that file.
//
//   make_example_log > tests/data/example_sine.csv
#include <cmath>
#include <cstdio>
#include <numbers>

#include "gaussian_noise.hpp"
#include "vse/model/truth_model.hpp"

int main() {
  using vse::model::TruthModel;
  vse::model::VehicleParams car = vse::model::paperVehicle();
  car.mu = 0.8;
  const TruthModel truth(car);
  vse::tools::GaussianNoise noise(1);
  const double period = 0.01, fine = 0.001, duration = 10.0;
  const double amplitude = 0.0085;  // rad road wheel: the 0.3 g reference (NOTES section 4)
  const double freq = 0.5;          // Hz
  auto steer = [&](double t) {
    return t < 1.0 ? 0.0 : amplitude * std::sin(2.0 * std::numbers::pi * freq * (t - 1.0));
  };
  auto accel = [](double t) {
    if (t < 2.0) return 0.0;
    if (t < 4.0) return 1.0;   // throttle
    if (t < 6.0) return -0.5;  // coast
    if (t < 8.0) return -2.0;  // braking in the turn
    return 0.0;
  };
  vse::model::TruthState s{30.0, 0.0, 0.0};
  std::printf("t,delta,ax,vx,r,ay,vx_true,vy_true,r_true,fxf_true,fxr_true,beta_true,ay_true\n");
  const int steps = static_cast<int>(std::lround(duration / period));
  const int sub = static_cast<int>(std::lround(period / fine));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * period;
    const double d = steer(t), a = accel(t);
    const vse::model::TruthForces f = truth.forces(s, d, a);
    std::printf("%.2f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, d,
                f.ax + 0.05 * noise.normal(), s.vx + 0.05 * noise.normal(),
                s.r + 3.2e-3 * noise.normal(), f.ay + 0.1 * noise.normal(), s.vx, s.vy, s.r, f.fxf,
                f.fxr, std::atan2(s.vy, s.vx), f.ay);
    for (int j = 0; j < sub; ++j) {
      const double tj = t + j * fine;
      s = truth.step(s, steer(tj), accel(tj), fine);
    }
  }
  return 0;
}
