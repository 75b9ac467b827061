// Point 5: the estimator's linear tire has exactly the truth tire's slope at zero slip, with
// load transfer; and the Magic Formula itself behaves as NOTES section 2 says.
#include <gtest/gtest.h>

#include <numbers>

#include "vse/model/tire.hpp"
#include "vse/model/truth_model.hpp"

namespace {

using namespace vse::model;

// Axle lateral force of the truth tire at slip alpha and axle load fz.
double truthAxleForce(const VehicleParams& p, double alpha, double fz) {
  const double n = p.tires_per_axle;
  return n * magicFormulaLateralForce(p.tire_lateral, p.mu, alpha, fz / n);
}

TEST(Tire, EstimatorStiffnessIsTheTruthSlopeAtZeroSlip) {
  for (double mu : {1.0, 0.8, 0.4}) {
    VehicleParams p = paperVehicle();
    p.mu = mu;
    for (double ax : {-8.0, -3.0, 0.0, 2.0, 4.0}) {
      const AxleLoads<double> fz = axleLoads<double>(p, ax);
      for (bool front : {true, false}) {
        const double load = front ? fz.front : fz.rear;
        const double h = 1e-6;  // rad
        const double slope = (truthAxleForce(p, h, load) - truthAxleForce(p, -h, load)) / (2 * h);
        const double stiffness = AxleCorneringStiffness<double>(p, front)(load);
        EXPECT_NEAR(stiffness / slope, 1.0, 1e-3)
            << "mu " << mu << " ax " << ax << (front ? " front" : " rear");
      }
    }
  }
}

// The stiffness's load slope (the input Jacobian's ax path) is the derivative of the axle
// stiffness, for both stiffness sources, on both sides of the Magic Formula slope's peak load
// (q = 1, about 2 a4 kN an axle).
TEST(Tire, StiffnessLoadSlopeIsTheDerivativeOfTheStiffness) {
  for (const VehicleParams& p : {paperVehicle(), paperConsistentLinearVehicle()}) {
    for (bool front : {true, false}) {
      const AxleCorneringStiffness<double> stiffness(p, front);
      for (double fz : {1000.0, 5000.0, 8456.0, 20000.0, 40000.0}) {
        const double h = 1e-5 * fz;
        const double fd = (stiffness(fz + h) - stiffness(fz - h)) / (2 * h);
        EXPECT_NEAR(stiffness.loadSlope(fz), fd, 1e-6 * std::abs(fd) + 1e-9) << "fz " << fz;
      }
    }
  }
}

TEST(Tire, StaticStiffnessMatchesNotes) {
  const VehicleParams p = paperVehicle();
  // NOTES section 2: static loads 8456 / 5475 N (g = 9.81; standard gravity 9.80665 here gives
  // 3 N less), stiffness 1.58e5 / 1.09e5 N/rad (two tires).
  EXPECT_NEAR(p.staticFrontLoad(), 8456.0 * kGravity / 9.81, 0.5);
  EXPECT_NEAR(p.staticRearLoad(), 5475.0 * kGravity / 9.81, 0.5);
  EXPECT_NEAR(AxleCorneringStiffness<double>(p, true)(p.staticFrontLoad()), 1.58e5, 0.01e5);
  EXPECT_NEAR(AxleCorneringStiffness<double>(p, false)(p.staticRearLoad()), 1.09e5, 0.01e5);
  // The consistent k1 is (2 a3 / a4) / 1000 * 180 / pi = 20.77 1/rad; the paper's literal 360
  // is 17.3x that (17.45x = 1000 pi / 180 for the unrounded 362.5; NOTES section 2).
  const VehicleParams literal = paperLiteralVehicle();
  const VehicleParams consistent = paperConsistentLinearVehicle();
  EXPECT_NEAR(consistent.front_stiffness_per_load, 20.77, 0.01);
  EXPECT_NEAR(literal.front_stiffness_per_load / consistent.front_stiffness_per_load, 17.33, 0.01);
}

TEST(Tire, MagicFormulaSaturatesAtMuTimesPeak) {
  VehicleParams p = paperVehicle();
  for (double mu : {1.0, 0.8, 0.4}) {
    p.mu = mu;
    const double fz = 4000.0;
    double peak = 0.0, peak_alpha = 0.0;
    for (double deg = 0.0; deg < 30.0; deg += 0.01) {
      const double f =
          magicFormulaLateralForce(p.tire_lateral, mu, deg * std::numbers::pi / 180.0, fz);
      if (f > peak) {
        peak = f;
        peak_alpha = deg;
      }
    }
    EXPECT_NEAR(peak, magicFormulaPeakForce(p.tire_lateral, mu, fz), 1e-6 * peak) << mu;
    EXPECT_GT(peak_alpha, 1.0);
    EXPECT_LT(peak_alpha, 15.0);
  }
}

TEST(Tire, LoadTransferMovesLoadForwardUnderBraking) {
  const VehicleParams p = paperVehicle();
  const AxleLoads<double> brake = axleLoads<double>(p, -5.0);
  EXPECT_GT(brake.front, p.staticFrontLoad());
  EXPECT_NEAR(brake.front + brake.rear, p.mass * kGravity, 1e-6);
  const AxleLoads<double> extreme = axleLoads<double>(p, -100.0);
  EXPECT_EQ(extreme.rear, 0.0);  // clamped, never negative
}

}  // namespace
