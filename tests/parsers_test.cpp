// The vehicle file and the sensor log: what a user writes is read exactly, and every error names
// its line.
#include <gtest/gtest.h>

#include "sensor_log.hpp"
#include "vse/model/vehicle_file.hpp"

namespace {

using namespace vse;
using model::VehicleFileError;

TEST(VehicleFile, ReadsAllKeysWithUnitsAndComments) {
  model::VehicleParams p = model::paperVehicle();
  const auto r = model::parseVehicleFile(
      "# my car\nmass = 1500   # kg\nyaw_inertia=2500\n lf = 1.1\nlr = 1.6\ncg_height = 0.55\n"
      "mu = 0.9\nsteering_ratio = 15.5\n\ncf = 120000\ncr = 140000\n",
      p);
  ASSERT_TRUE(r.ok()) << model::describe(r.error) << " line " << r.line;
  EXPECT_EQ(p.mass, 1500.0);
  EXPECT_EQ(p.yaw_inertia, 2500.0);
  EXPECT_EQ(p.lf, 1.1);
  EXPECT_EQ(p.mu, 0.9);
  EXPECT_EQ(p.stiffness_source, model::StiffnessSource::kLoadProportional);
  // cf, cr are at static load: the per-load coefficient times the static load gives them back.
  EXPECT_NEAR(p.front_stiffness_per_load * p.staticFrontLoad(), 120000.0, 1e-6);
  EXPECT_NEAR(p.rear_stiffness_per_load * p.staticRearLoad(), 140000.0, 1e-6);
}

TEST(VehicleFile, TireCoefficientsGiveTheMagicFormulaSlope) {
  model::VehicleParams p = model::paperVehicle();
  const auto r = model::parseVehicleFile(
      "mass=1420\nyaw_inertia=1660\nlf=1.01\nlr=1.56\ncg_height=0.709\na3 = 2500\na4 = 13\n", p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(p.stiffness_source, model::StiffnessSource::kMagicFormulaSlope);
  EXPECT_EQ(p.tire_lateral.a3, 2500.0);
  EXPECT_EQ(p.tire_lateral.a4, 13.0);
}

struct BadCase {
  const char* text;
  VehicleFileError error;
  int line;
  const char* key;
};

TEST(VehicleFile, EveryErrorNamesItsLineAndKey) {
  const char* base = "mass=1420\nyaw_inertia=1660\nlf=1.01\nlr=1.56\ncg_height=0.709\n";
  const BadCase cases[] = {
      {"mass=1420\nwheelbase = 2.6\n", VehicleFileError::kUnknownKey, 2, "wheelbase"},
      {"mass=1420\nlf = one\n", VehicleFileError::kBadNumber, 2, "lf"},
      {"mass=1420\nlf 1.0\n", VehicleFileError::kSyntax, 2, "lf 1.0"},
      {"mass = -5\n", VehicleFileError::kOutOfRange, 1, "mass"},
      {"mass = nan\n", VehicleFileError::kOutOfRange, 1, "mass"},
      {"mass=1420\nmass=1500\n", VehicleFileError::kDuplicateKey, 2, "mass"},
      {"mass=1420\nyaw_inertia=1660\nlf=1.01\nlr=1.56\n", VehicleFileError::kMissingKey, 0,
       "cg_height"},
  };
  for (const BadCase& c : cases) {
    model::VehicleParams p;
    const auto r = model::parseVehicleFile(c.text, p);
    EXPECT_EQ(r.error, c.error) << c.text;
    EXPECT_EQ(r.line, c.line) << c.text;
    EXPECT_EQ(r.key, c.key) << c.text;
  }
  model::VehicleParams p;
  const std::string only_cf = std::string(base) + "cf = 100000\n";
  const auto r = model::parseVehicleFile(only_cf, p);
  EXPECT_EQ(r.error, VehicleFileError::kIncompleteStiffness);
  EXPECT_EQ(r.key, "cr");
}

TEST(SensorLog, ParsesEmptyCellsAsMissingAndKeepsExtraColumns) {
  tools::SensorLog log;
  tools::ParseError e;
  ASSERT_TRUE(tools::parseSensorLog(
      "ay,t,delta,ax,vx,r,beta_true\n0.1,0.00,0.01,0.5,30,,0.002\n0.2,0.01,0.01,0.5,,0.1,nan\n",
      log, e))
      << e.message;
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_EQ(log.rows[0].present, 0b101u);  // vx and ay, no r
  EXPECT_EQ(log.rows[0].meas[2], 0.1);
  EXPECT_EQ(log.rows[1].present, 0b110u);
  EXPECT_EQ(log.extraColumn("beta_true"), 0);
  EXPECT_EQ(log.rows[0].extra[0], 0.002);
  EXPECT_TRUE(std::isnan(log.rows[1].extra[0]));
}

TEST(SensorLog, MalformedLinesAreErrorsWithTheirLineNumber) {
  const std::pair<const char*, std::size_t> cases[] = {
      {"t,delta,ax,vx,r\n0,0,0,30,0\n", 1},                        // missing column ay
      {"t,delta,ax,vx,r,ay\n0,0,0,30,0,0\n0.01,0,0,30,0\n", 3},    // too few cells
      {"t,delta,ax,vx,r,ay\n0,0,0,30,0,0\n0.01,0,0,3O,0,0\n", 3},  // letter O
      {"t,delta,ax,vx,r,ay\n0,0,0,30,0,0\n0,0,0,30,0,0\n", 3},     // time does not increase
      {"t,delta,ax,vx,r,ay\n,0,0,30,0,0\n", 2},                    // no time
  };
  for (const auto& [text, line] : cases) {
    tools::SensorLog log;
    tools::ParseError e;
    EXPECT_FALSE(tools::parseSensorLog(text, log, e)) << text;
    EXPECT_EQ(e.line, line) << text << ": " << e.message;
  }
}

}  // namespace
