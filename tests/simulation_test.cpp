// Issue 3, point 4: every manoeuvre matches its definition (amplitude, rates, timing); the truth
// model's steady-state cornering matches the linear single-track model's understeer gradient at
// small ay and saturates at about mu g; the simulator is deterministic per seed.
#include <gtest/gtest.h>

#include <numbers>

#include "maneuver.hpp"
#include "simulator.hpp"
#include "vse/model/single_track_model.hpp"
#include "vse/model/truth_model.hpp"

namespace {

using namespace vse;
using tools::Maneuver;
constexpr double kDeg = std::numbers::pi / 180.0;

Maneuver builtIn(const char* name, const model::VehicleParams& car = model::paperVehicle()) {
  Maneuver m;
  EXPECT_TRUE(Maneuver::builtIn(name, car, 30.0, m)) << name;
  return m;
}

// Largest handwheel rate over [t0, t1], deg/s.
double maxHandwheelRate(const Maneuver& m, double t0, double t1) {
  double best = 0.0;
  const double h = 1e-4;
  for (double t = t0; t < t1; t += h) {
    best = std::max(best, std::abs(m.steer(t + h) - m.steer(t)) / h * m.steeringRatio() / kDeg);
  }
  return best;
}

TEST(Maneuver, ReferenceAmplitudeGivesPointThreeG) {
  const model::VehicleParams car = model::paperVehicle();
  const Maneuver m = builtIn("sine", car);
  // Linear single-track model: delta = (L / V^2 + K) ay, K = m / L (lr / Cf - lf / Cr).
  const double cf = 1.58e5, cr = 1.09e5;  // N/rad, NOTES section 2 (rounded)
  const double K = car.mass / car.wheelbase() * (car.lr / cf - car.lf / cr);
  const double expected = (car.wheelbase() / 900.0 + K) * 0.3 * model::kGravity;
  EXPECT_NEAR(m.referenceAmplitude(), expected, 1e-2 * expected);
  // 8.5 deg at the handwheel (NOTES section 4 says about 7.8 for a stiffer reading of the tire).
  EXPECT_NEAR(m.referenceAmplitude() * car.steering_ratio / kDeg, 8.54, 0.05);
}

TEST(Maneuver, SineHasItsAmplitudeAndFrequency) {
  const Maneuver m = builtIn("sine");
  const double A = m.referenceAmplitude();
  EXPECT_EQ(m.steer(1.9), 0.0);
  EXPECT_NEAR(m.steer(2.5), A, 1e-12);    // quarter period of 0.5 Hz
  EXPECT_NEAR(m.steer(3.0), 0.0, 1e-12);  // half period
  EXPECT_NEAR(m.steer(3.5), -A, 1e-12);
}

TEST(Maneuver, JTurnRampsAtThousandDegreesPerSecondToEightA) {
  const Maneuver m = builtIn("jturn");
  const double A = m.referenceAmplitude();
  EXPECT_NEAR(maxHandwheelRate(m, 1.5, 4.0), 1000.0, 1.0);
  const double t_peak = 2.0 + 8.0 * A * m.steeringRatio() / (1000.0 * kDeg);
  EXPECT_NEAR(m.steer(t_peak + 1e-3), 8.0 * A, 1e-12);
  EXPECT_LT(m.steer(t_peak - 0.01), 8.0 * A);
  EXPECT_NEAR(m.steer(15.0), 8.0 * A, 1e-12);  // held
}

TEST(Maneuver, FishhookTiming) {
  const Maneuver m = builtIn("fishhook");
  const double A = m.referenceAmplitude(), ratio = m.steeringRatio();
  const double rate = 720.0 * kDeg, peak = 6.5 * A * ratio;
  const double t1 = 2.0 + peak / rate, t2 = t1 + 0.25, t3 = t2 + 2.0 * peak / rate, t4 = t3 + 3.0;
  EXPECT_NEAR(maxHandwheelRate(m, 1.5, 12.0), 720.0, 1.0);
  EXPECT_NEAR(m.steer(t1 + 0.01), 6.5 * A, 1e-12);  // dwell at +6.5 A
  EXPECT_NEAR(m.steer(t2 - 0.01), 6.5 * A, 1e-12);
  EXPECT_NEAR(m.steer(t3 + 0.01), -6.5 * A, 1e-12);  // countersteer to -6.5 A, held 3 s
  EXPECT_NEAR(m.steer(t4 - 0.01), -6.5 * A, 1e-12);
  EXPECT_NEAR(m.steer(t4 + peak / rate + 0.01), 0.0, 1e-12);  // and back to zero
}

TEST(Maneuver, DoubleLaneChangeMovesThreePointFiveMetresAndBack) {
  const Maneuver m = builtIn("dlc");
  // The steering is the ideal lateral acceleration times the steady-state gain: integrating
  // that acceleration twice gives the lateral offset of the ideal path.
  const double gain = m.referenceAmplitude() / (0.3 * model::kGravity);
  double v = 0.0, y = 0.0, y_max = 0.0;
  const double h = 1e-4;
  for (double t = 0.0; t < 10.0; t += h) {
    v += m.steer(t) / gain * h;
    y += v * h;
    y_max = std::max(y_max, y);
  }
  EXPECT_NEAR(y_max, 3.5, 0.02);
  EXPECT_NEAR(y, 0.0, 0.02);  // back in the original lane
  EXPECT_NEAR(v, 0.0, 1e-3);
  EXPECT_NEAR(m.steer(2.0 + 2.5 / 4.0) / gain, 2.0 * std::numbers::pi * 3.5 / (2.5 * 2.5), 1e-6);
}

TEST(Maneuver, SlalomFrequencyFromConeSpacing) {
  const Maneuver m = builtIn("slalom");
  const double f = 30.0 / 36.0;
  EXPECT_NEAR(m.steer(2.0 + 0.25 / f), 2.0 * m.referenceAmplitude(), 1e-12);
  EXPECT_NEAR(m.steer(2.0 + 0.5 / f), 0.0, 1e-12);
  EXPECT_EQ(m.steer(2.0 + 5.0 / f + 0.1), 0.0);  // five periods
}

TEST(Maneuver, AxPhases) {
  EXPECT_EQ(Maneuver::standardAx(0.5), 0.0);
  EXPECT_EQ(Maneuver::standardAx(1.5), 1.0);    // acceleration
  EXPECT_EQ(Maneuver::standardAx(5.0), 0.0);    // constant speed through the transient manoeuvres
  EXPECT_EQ(Maneuver::standardAx(11.0), -2.0);  // braking
  EXPECT_EQ(Maneuver::standardAx(13.0), -0.5);  // coasting
  EXPECT_EQ(Maneuver::standardAx(16.0), 0.0);
  // The transient manoeuvres end before the braking starts.
  for (const char* name : {"dlc", "fishhook", "slalom"}) {
    const Maneuver m = builtIn(name);
    for (double t = 10.0; t < 20.0; t += 0.01) ASSERT_EQ(m.steer(t), 0.0) << name << " at " << t;
  }
}

TEST(Maneuver, ProfileInterpolatesAndRejectsBadLines) {
  Maneuver m;
  std::string error;
  ASSERT_TRUE(Maneuver::fromCsv("t,delta,ax\n0,0,0\n1,0.02,-1\n", m, error)) << error;
  EXPECT_NEAR(m.at(0.5).delta, 0.01, 1e-15);
  EXPECT_NEAR(m.at(0.5).ax, -0.5, 1e-15);
  EXPECT_EQ(m.at(3.0).delta, 0.02);  // held after the end
  EXPECT_FALSE(Maneuver::fromCsv("t,delta,ax\n0,0,0\n1,x,0\n", m, error));
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
  EXPECT_FALSE(Maneuver::fromCsv("time,steer\n", m, error));
  EXPECT_FALSE(Maneuver::fromCsv("t,delta,ax\n1,0,0\n0.5,0,0\n", m, error));
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
}

// Constant steer, no longitudinal force: the steady state of the truth model.
double steadyLateralAcceleration(const model::VehicleParams& car, double delta) {
  const model::TruthModel truth(car);
  model::TruthState s{30.0, 0.0, 0.0};
  for (int k = 0; k < 8000; ++k) s = truth.step(s, delta, 0.0, 0.001);
  return truth.forces(s, delta, 0.0).ay;
}

TEST(TruthModel, SteadyCorneringMatchesTheUndersteerGradientAtSmallAy) {
  model::VehicleParams car = model::paperVehicle();
  car.mu = 0.8;
  const double delta = Maneuver::steadyStateSteer(car, 30.0, 0.5);  // 0.05 g
  const model::TruthModel truth(car);
  model::TruthState s{30.0, 0.0, 0.0};
  for (int k = 0; k < 8000; ++k) s = truth.step(s, delta, 0.0, 0.001);
  // The truth's speed drifts a little (no drive force, lateral forces have a component along x),
  // so compare at the speed it ends at.
  const double ay = truth.forces(s, delta, 0.0).ay;
  const double expected = delta / Maneuver::steadyStateSteer(car, s.vx, 1.0);
  EXPECT_NEAR(ay / expected, 1.0, 0.02) << "ay " << ay << " expected " << expected;
}

TEST(TruthModel, SaturatesAtAboutMuG) {
  for (double mu : {0.8, 0.4}) {
    model::VehicleParams car = model::paperVehicle();
    car.mu = mu;
    double best = 0.0;
    for (double delta = 0.02; delta < 0.2; delta += 0.02) {
      best = std::max(best, std::abs(steadyLateralAcceleration(car, delta)));
    }
    EXPECT_GT(best, 0.85 * mu * model::kGravity) << mu;
    EXPECT_LT(best, 1.15 * mu * model::kGravity) << mu;
    std::printf("mu %.1f: steady-state ay peaks at %.2f m/s^2 = %.2f mu g\n", mu, best,
                best / (mu * model::kGravity));
  }
}

TEST(Simulator, DeterministicPerSeed) {
  const Maneuver m = builtIn("dlc");
  tools::SimulationConfig c;
  c.duration = 5.0;
  const std::string a = tools::toCsv(tools::simulate(m, c));
  const std::string b = tools::toCsv(tools::simulate(m, c));
  EXPECT_EQ(a, b);
  c.seed = 2;
  EXPECT_NE(a, tools::toCsv(tools::simulate(m, c)));
}

TEST(Simulator, NoiseHasItsDocumentedSigma) {
  const Maneuver m = builtIn("sine");
  tools::SimulationConfig c;
  const auto s = tools::simulate(m, c);
  double sr = 0.0, sv = 0.0;
  for (const auto& x : s) {
    sr += (x.r - x.r_true) * (x.r - x.r_true);
    sv += (x.vx - x.vx_true) * (x.vx - x.vx_true);
  }
  const double n = static_cast<double>(s.size());
  EXPECT_NEAR(std::sqrt(sr / n), 2.5e-3, 0.1 * 2.5e-3);
  EXPECT_NEAR(std::sqrt(sv / n), 0.03, 0.1 * 0.03);
}

TEST(Simulator, BiasAndScaleErrorsAreApplied) {
  const Maneuver m = builtIn("sine");
  tools::SimulationConfig c;
  c.noise = {0, 0, 0, 0, 0};
  c.errors = {0.01, 0.2, -0.1, 0.02};
  const auto s = tools::simulate(m, c);
  EXPECT_NEAR(s[100].r - s[100].r_true, 0.01, 1e-12);
  EXPECT_NEAR(s[100].ay - s[100].ay_true, 0.2, 1e-12);
  EXPECT_NEAR(s[100].vx / s[100].vx_true, 1.02, 1e-12);
}

TEST(Simulator, MatchedTruthIsTheEstimatorsModel) {
  // Noise-free matched data: the estimator, given the logged sensor inputs (delta, ax), computes
  // the logged ay and ax from the true state exactly, and its discrete model (eq 26, this
  // sample's input held over the period) gives the next sample's true Vx, Vy and r. The
  // estimator's load transfer uses the accelerometer's ax, so the truth's must too; the J-turn
  // (Fyf sin(delta) / m about 1.5 m/s^2) is where a truth using the driver's demand instead
  // differs by 0.5 m/s^2 in ay. A continuous truth (RK4 at 1 ms) differs from eq 26 at 10 ms by
  // the Euler step's error: noise-free, that alone cost a fixed EKF 1.5e-4 rad of beta RMSE on
  // the J-turn.
  for (const char* name : {"sine", "jturn"}) {
    const Maneuver m = builtIn(name);
    tools::SimulationConfig c;
    c.truth = tools::TruthMode::kMatched;
    c.noise = {0, 0, 0, 0, 0};
    const auto s = tools::simulate(m, c);
    const model::SingleTrackModel<double> model(c.car, model::ModelOptions{});
    for (std::size_t k = 0; k < s.size(); k += 97) {
      const auto ctx =
          model.context({s[k].delta, s[k].ax}, s[k].vx_true, model::LateralMode::kDynamic);
      const model::SingleTrackModel<double>::State x(s[k].vx_true, s[k].vy_true, s[k].r_true,
                                                     s[k].fxf_true, s[k].fxr_true);
      EXPECT_NEAR(model.lateralAcceleration(ctx, x), s[k].ay, 1e-9) << name << " t " << s[k].t;
      EXPECT_NEAR(model.derivative(ctx, x)(0) - x(1) * x(2), s[k].ax, 1e-9)
          << name << " t " << s[k].t;
      if (k + 1 == s.size()) continue;
      const auto next = model.transition(ctx, x, c.period);
      EXPECT_NEAR(next(0), s[k + 1].vx_true, 1e-9) << name << " t " << s[k].t;
      EXPECT_NEAR(next(1), s[k + 1].vy_true, 1e-12) << name << " t " << s[k].t;
      EXPECT_NEAR(next(2), s[k + 1].r_true, 1e-12) << name << " t " << s[k].t;
    }
  }
}

}  // namespace
