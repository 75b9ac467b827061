// Vehicle profiles and the start-up DBC reader: the reader agrees with the build-time generator
// on vse's own DBC, reads a real car's DBC (and never crashes on a broken one), the default
// profile is the built-in protocol, and every profile mistake names its file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>

#include "signal_def_expect.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/estimator/config.hpp"
#include "vse/profile/dbc_file.hpp"
#include "vse/profile/vehicle_profile.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace {

using vse::profile::DbcFile;
using vse::profile::VehicleProfile;

const std::string kRoot = VSE_SOURCE_DIR;
const std::string kVseDbc = kRoot + "/firmware/protocol/vse.dbc";
const std::string kRav4Dbc =
    kRoot + "/firmware/profiles/toyota-rav4/toyota_new_mc_pt_generated.dbc";
const std::string kRav4Profile = kRoot + "/firmware/profiles/toyota-rav4/rav4.profile";
const std::string kVseProfile = kRoot + "/firmware/profiles/vse.profile";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DbcFile, AgreesWithTheBuildTimeGeneratorOnVseDbc) {
  DbcFile dbc;
  std::string error;
  ASSERT_TRUE(vse::profile::loadDbc(kVseDbc, dbc, error)) << error;
  ASSERT_EQ(dbc.messages.size(), std::size(vse::protocol::kAllMessages));
  for (const vse::can::MessageDef* generated : vse::protocol::kAllMessages) {
    const auto* m = dbc.message(generated->name);
    ASSERT_NE(m, nullptr) << generated->name;
    EXPECT_EQ(m->id, generated->id);
    EXPECT_EQ(m->extended, generated->extended);
    EXPECT_EQ(m->dlc, generated->dlc);
    EXPECT_EQ(m->cycle_ms, generated->cycle_ms);
    EXPECT_TRUE(m->has_data_id);
    EXPECT_EQ(m->data_id, generated->data_id);
    ASSERT_EQ(m->signals.size(), generated->signal_count);
    for (std::uint8_t i = 0; i < generated->signal_count; ++i) {
      vse::test::expectSameSignal(m->signals[i].def, generated->signal(i));
    }
  }
}

TEST(DbcFile, ReadsTheRav4DbcWithMotorolaSignedAndSkippedSections) {
  DbcFile dbc;
  std::string error;
  ASSERT_TRUE(vse::profile::loadDbc(kRav4Dbc, dbc, error)) << error;
  EXPECT_EQ(dbc.messages.size(), 58u);
  const auto* steer = dbc.message("STEER_ANGLE_SENSOR");
  ASSERT_NE(steer, nullptr);
  EXPECT_EQ(steer->id, 0x25u);
  const auto* angle = steer->signal("STEER_ANGLE");
  ASSERT_NE(angle, nullptr);
  EXPECT_EQ(angle->def.start_bit, 3);
  EXPECT_EQ(angle->def.length, 12);
  EXPECT_EQ(angle->def.order, vse::can::ByteOrder::kMotorola);
  EXPECT_TRUE(angle->def.is_signed);
  EXPECT_EQ(angle->def.factor, 1.5);
  EXPECT_TRUE(angle->def.hasRange());  // [-500|500] is a real range
  // ACCEL_Y's [0|65535] is a raw placeholder (its values are negative half the time): unchecked.
  const auto* ay = dbc.message("KINEMATICS")->signal("ACCEL_Y");
  ASSERT_NE(ay, nullptr);
  EXPECT_FALSE(ay->def.hasRange());
  EXPECT_EQ(ay->def.offset, -18.375);
  // An unscaled [0|255] counter keeps its range.
  EXPECT_TRUE(dbc.message("SPEED")->signal("ENCODER")->def.hasRange());
  EXPECT_EQ(dbc.message("SPEED")->cycle_ms, 0);  // opendbc gives no cycle times
}

TEST(DbcFile, SkipsMultiLineCommentsAndUnknownSections) {
  const std::string text =
      "VERSION \"\"\nNS_ :\n  CM_\n  BA_DEF_\nBS_:\nBU_: A B\n"
      "BO_ 291 ONE: 8 A\n SG_ X : 7|8@0+ (1,0) [0|0] \"\" B\n\n"
      "CM_ SG_ 291 X \"a comment\nover two lines; with BO_ 5 FAKE: 8 A inside\";\n"
      "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 1000;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 291 20;\n"
      "VAL_TABLE_ T 1 \"one\" ;\nSIG_VALTYPE_ 291 X : 1;\n"
      "BO_ 2147484000 EXT: 4 A\n SG_ Y : 0|16@1- (0.5,-1) [-100|100] \"m/s\" B\n"
      "VAL_ 2147484000 Y -32768 \"SNA\" 0 \"zero\" ;\n";
  DbcFile dbc;
  std::string error;
  ASSERT_TRUE(vse::profile::parseDbc(text, "t.dbc", dbc, error)) << error;
  ASSERT_EQ(dbc.messages.size(), 2u);
  EXPECT_EQ(dbc.messages[0].cycle_ms, 20);
  EXPECT_TRUE(dbc.messages[1].extended);
  EXPECT_EQ(dbc.messages[1].id, 2147484000u - 0x80000000u);
  EXPECT_TRUE(dbc.messages[1].signals[0].def.has_invalid);
  EXPECT_EQ(dbc.messages[1].signals[0].def.invalid_raw, -32768);
  EXPECT_EQ(dbc.messages[1].signals[0].def.unit, "m/s");
}

TEST(DbcFile, MalformedStatementsNameFileAndLine) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"BO_ 1 A: 8 X\n SG_ S : 7|8@0+ (1,0) [0|0 \"\" X\n", "t.dbc:2: malformed SG_ in A"},
      {"\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n", "t.dbc:2: SG_ outside a BO_"},
      {"BO_ x A: 8 X\n", "t.dbc:1: malformed BO_"},
      {"BO_ 1 A: 8 X\n SG_ S : 60|8@1+ (1,0) [0|0] \"\" X\n", "t.dbc:2: malformed SG_ in A: bits"},
      {"BO_ 1 A: 12 X\n", "t.dbc:1: message A: dlc 12"},
      {"BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (0,0) [0|0] \"\" X\n", "t.dbc:2: malformed SG_ in A: factor"},
  };
  for (const Case& c : cases) {
    DbcFile dbc;
    std::string error;
    EXPECT_FALSE(vse::profile::parseDbc(c.text, "t.dbc", dbc, error)) << c.text;
    EXPECT_EQ(error.rfind(c.expected, 0), 0u) << error;
  }
}

// Every prefix of a real DBC, and copies with bytes overwritten, parse or fail cleanly (the
// sanitizer build would catch an out-of-bounds read).
TEST(DbcFile, TruncatedOrDamagedFilesNeverCrash) {
  const std::string text = readFile(kRav4Dbc);
  ASSERT_GT(text.size(), 10000u);
  int failures = 0;
  for (std::size_t n = 0; n < text.size(); n += 211) {
    DbcFile dbc;
    std::string error;
    if (!vse::profile::parseDbc(std::string_view(text).substr(0, n), "t.dbc", dbc, error)) {
      ++failures;
      EXPECT_EQ(error.rfind("t.dbc:", 0), 0u) << error;
    }
  }
  const char junk[] = {'"', '\n', '|', '@', ':', '(', '\0', '\xff', '-', ' '};
  for (std::size_t i = 0; i < text.size(); i += 173) {
    std::string damaged = text;
    damaged[i] = junk[i % sizeof junk];
    DbcFile dbc;
    std::string error;
    if (!vse::profile::parseDbc(damaged, "t.dbc", dbc, error)) ++failures;
  }
  EXPECT_GT(failures, 0) << "some cuts land inside an SG_ line and must be reported";
}

TEST(VehicleProfile, TheDefaultProfileIsTheBuiltInProtocol) {
  VehicleProfile p;
  std::string error;
  ASSERT_TRUE(vse::profile::loadProfile(kVseProfile, p, error)) << error;
  const vse::app::InputProtocol builtin = vse::app::vseInputProtocol();
  ASSERT_EQ(p.protocol.message_count, builtin.message_count);
  for (int i = 0; i < builtin.message_count; ++i) {
    const auto& a = p.protocol.messages[i];
    const auto& b = builtin.messages[i];
    EXPECT_EQ(a.message->id, b.message->id);
    EXPECT_EQ(a.message->dlc, b.message->dlc);
    EXPECT_EQ(a.message->cycle_ms, b.message->cycle_ms);
    EXPECT_EQ(a.message->protection, b.message->protection);
    EXPECT_EQ(a.message->data_id, b.message->data_id);
    EXPECT_EQ(a.triggers_step, b.triggers_step);
    ASSERT_EQ(a.signal_count, b.signal_count);
    for (int s = 0; s < b.signal_count; ++s) {
      EXPECT_EQ(a.signals[s].quantity, b.signals[s].quantity);
      EXPECT_EQ(a.signals[s].signal, b.signals[s].signal);
      EXPECT_DOUBLE_EQ(a.signals[s].to_si, b.signals[s].to_si);
    }
  }
  const vse::model::VehicleParams paper = vse::estimator::defaultConfig().vehicle;
  EXPECT_EQ(p.vehicle.mass, paper.mass);
  EXPECT_EQ(p.vehicle.yaw_inertia, paper.yaw_inertia);
  EXPECT_EQ(p.vehicle.lf, paper.lf);
  EXPECT_EQ(p.vehicle.lr, paper.lr);
  EXPECT_EQ(p.vehicle.cg_height, paper.cg_height);
  EXPECT_EQ(p.vehicle.steering_ratio, paper.steering_ratio);
  EXPECT_EQ(p.vehicle.stiffness_source, paper.stiffness_source);
}

TEST(VehicleProfile, TheRav4ProfileMapsTheCarsSignals) {
  VehicleProfile p;
  std::string error;
  ASSERT_TRUE(vse::profile::loadProfile(kRav4Profile, p, error)) << error;
  using vse::app::Quantity;
  ASSERT_EQ(p.protocol.message_count, 3);
  const auto& steer = p.protocol.messages[p.protocol.messageOf(Quantity::kSteeringWheelAngle)];
  EXPECT_EQ(steer.message->id, 0x25u);
  ASSERT_EQ(steer.signal_count, 2);  // STEER_ANGLE + STEER_FRACTION
  EXPECT_DOUBLE_EQ(steer.signals[0].to_si, vse::app::kDegToRad);
  EXPECT_DOUBLE_EQ(steer.signals[1].to_si, vse::app::kDegToRad);
  const auto& kin = p.protocol.messages[p.protocol.messageOf(Quantity::kYawRate)];
  EXPECT_EQ(kin.message->id, 0x24u);
  EXPECT_TRUE(kin.triggers_step);
  EXPECT_EQ(kin.message->cycle_ms, 12);
  EXPECT_EQ(kin.message->protection, vse::can::Protection::kNone);
  EXPECT_EQ(p.protocol.messageOf(Quantity::kLateralAccel),
            p.protocol.messageOf(Quantity::kYawRate));
  EXPECT_DOUBLE_EQ(kin.signals[1].to_si, -1.0);  // ACCEL_Y reads -u*r
  EXPECT_DOUBLE_EQ(kin.signals[2].to_si, -1.0);  // ACCEL_X is positive when braking
  const auto& speed = p.protocol.messages[p.protocol.messageOf(Quantity::kSpeed)];
  EXPECT_EQ(speed.message->id, 0xB4u);
  EXPECT_EQ(speed.message->protection, vse::can::Protection::kToyotaChecksum);
  EXPECT_EQ(speed.message->cycle_ms, 24);
  EXPECT_DOUBLE_EQ(speed.signals[0].to_si, vse::app::kKmhToMs);
  EXPECT_EQ(p.vehicle.mass, 1792.0);
  EXPECT_NEAR(p.vehicle.lf + p.vehicle.lr, 2.65, 1e-12);
  EXPECT_EQ(p.vehicle.steering_ratio, 16.88);
  EXPECT_EQ(p.vehicle.stiffness_source, vse::model::StiffnessSource::kLoadProportional);
  EXPECT_TRUE(p.offsets.enabled);
}

TEST(VehicleProfile, WeightedSumsAndAlternativeSpeedSources) {
  std::string text = readFile(kRav4Profile);
  const std::string from = "message = SPEED\nsignals = SPEED\n";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(),
               "message = WHEEL_SPEEDS\nsignals = 0.25*WHEEL_SPEED_FL + 0.25*WHEEL_SPEED_FR + "
               "0.25*WHEEL_SPEED_RL + 0.25*WHEEL_SPEED_RR\n");
  text.replace(text.find("[message SPEED]\nprotection = toyota-checksum"),
               std::string("[message SPEED]\nprotection = toyota-checksum").size(),
               "[message WHEEL_SPEEDS]\nprotection = none");
  VehicleProfile p;
  std::string error;
  ASSERT_TRUE(vse::profile::parseProfile(text, kRav4Profile, p, error)) << error;
  const auto& speed = p.protocol.messages[p.protocol.messageOf(vse::app::Quantity::kSpeed)];
  EXPECT_EQ(speed.message->id, 0xAAu);
  ASSERT_EQ(speed.signal_count, 4);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(speed.signals[i].to_si, 0.25 / 3.6);
}

// [filter] carries the tunables of the command lines under key names; without it the default
// tunables stand.
TEST(VehicleProfile, TheFilterSectionCarriesTheTunables) {
  const vse::estimator::FilterConfig defaults = vse::estimator::defaultConfig();
  VehicleProfile p;
  std::string error;
  ASSERT_TRUE(vse::profile::loadProfile(kRav4Profile, p, error)) << error;
  vse::estimator::FilterConfig c = defaults;
  p.tunables.applyTo(c);
  EXPECT_EQ(c.adapt_process_noise, defaults.adapt_process_noise);
  EXPECT_EQ(c.adapt_measurement_noise, defaults.adapt_measurement_noise);
  EXPECT_EQ(c.input_noise, defaults.input_noise);
  EXPECT_EQ(c.diagonal_q, defaults.diagonal_q);
  EXPECT_EQ(c.q0, defaults.q0);
  EXPECT_EQ(c.r0, defaults.r0);
  EXPECT_EQ(c.stiffness_uncertainty, 0.1) << "the RAV4's stiffnesses are scaled, not measured";
  EXPECT_EQ(c.lowest_friction, 0.4) << "a road car meets wet roads";

  std::string text = readFile(kRav4Profile);
  const std::string section = "[filter]\nstiffness_uncertainty = 0.1\nlowest_friction = 0.4\n";
  const auto at = text.find(section);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, section.size(),
               "[filter]\nadapt_noise = both\ninput_noise = 0.0002,0.05\nq_form = diagonal\n"
               "q0 = 0.0004,4e-05,4e-05,1e5,1e5\nr0 = 0.01,4e-05,0.04\n"
               "stiffness_uncertainty = 0.05\nlowest_friction = 0.3\n");
  ASSERT_TRUE(vse::profile::parseProfile(text, kRav4Profile, p, error)) << error;
  c = defaults;
  p.tunables.applyTo(c);
  EXPECT_TRUE(c.adapt_process_noise);
  EXPECT_TRUE(c.adapt_measurement_noise);
  EXPECT_EQ(c.input_noise, (std::array<double, 2>{0.0002, 0.05}));
  EXPECT_TRUE(c.diagonal_q);
  EXPECT_EQ(c.q0, (std::array<double, 5>{4e-4, 4e-5, 4e-5, 1e5, 1e5}));
  EXPECT_EQ(c.r0, (std::array<double, 3>{0.01, 4e-5, 0.04}));
  EXPECT_EQ(c.stiffness_uncertainty, 0.05);
  EXPECT_EQ(c.lowest_friction, 0.3);
  EXPECT_EQ(c.vehicle.mass, defaults.vehicle.mass) << "[filter] sets the tunables only";
}

// Point 4 of the issue: each mistake is reported with the file and the line to look at.
struct ProfileMistake {
  const char* what;
  const char* from;  // text in rav4.profile
  const char* to;    // what the mistake makes of it
  const char* expected;
};

// Named by what it is, not by gtest's dump of the struct's pointers (ASLR made them differ from
// one build's test list to the next).
void PrintTo(const ProfileMistake& m, std::ostream* os) {
  *os << m.what;
}
std::string mistakeName(const testing::TestParamInfo<ProfileMistake>& info) {
  std::string name = info.param.what;
  std::replace_if(
      name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); },
      '_');
  return name;
}

class ProfileMistakes : public testing::TestWithParam<ProfileMistake> {};

int lineOf(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

TEST_P(ProfileMistakes, NameTheFileAndLine) {
  const ProfileMistake& m = GetParam();
  std::string text = readFile(kRav4Profile);
  const auto at = text.find(m.from);
  ASSERT_NE(at, std::string::npos) << m.from;
  text.replace(at, std::string(m.from).size(), m.to);
  VehicleProfile p;
  std::string error;
  const std::string path = kRoot + "/firmware/profiles/toyota-rav4/car.profile";
  ASSERT_FALSE(vse::profile::parseProfile(text, path, p, error)) << m.what;
  // The line is one of the changed text's, or that of the section a missing key belongs to.
  bool names_line =
      error.rfind(path + ":" + std::to_string(lineOf(text, text.rfind('[', at))) + ": ", 0) == 0;
  for (int line = lineOf(text, at); line <= lineOf(text, at + std::string(m.to).size()); ++line) {
    names_line = names_line || error.rfind(path + ":" + std::to_string(line) + ": ", 0) == 0;
  }
  EXPECT_TRUE(names_line) << m.what << ": " << error;
  EXPECT_NE(error.find(m.expected), std::string::npos) << m.what << ": " << error;
}

INSTANTIATE_TEST_SUITE_P(
    EachKind, ProfileMistakes,
    testing::Values(
        ProfileMistake{"unknown signal", "signals = YAW_RATE", "signals = YAW_RATES",
                       "message KINEMATICS has no signal 'YAW_RATES'"},
        ProfileMistake{"unknown signal in a sum", "STEER_ANGLE + STEER_FRACTION",
                       "STEER_ANGLE + STEER_FRAC", "no signal 'STEER_FRAC'"},
        ProfileMistake{"message not in the DBC", "message = KINEMATICS\nsignals = ACCEL_Y",
                       "message = KINEMATIC\nsignals = ACCEL_Y", "message 'KINEMATIC' is not in"},
        ProfileMistake{"message not named", "message = SPEED\n", "",
                       "[speed]: missing 'message = NAME'"},
        ProfileMistake{"unit of another dimension", "unit = deg/s", "unit = deg",
                       "unit 'deg' is not an angular rate unit (deg/s, rad/s)"},
        ProfileMistake{"unit the DBC contradicts", "unit = km/h", "unit = m/s",
                       "but the DBC gives SPEED in 'km/h'"},
        ProfileMistake{"bad sign", "signals = ACCEL_X\nunit = m/s^2\nsign = -1",
                       "signals = ACCEL_X\nunit = m/s^2\nsign = minus",
                       "sign 'minus': expected +1 or -1"},
        ProfileMistake{"sign missing", "signals = ACCEL_Y\nunit = m/s^2\nsign = -1",
                       "signals = ACCEL_Y\nunit = m/s^2", "missing 'sign = +1 or -1'"},
        ProfileMistake{"missing vehicle parameter", "yaw_inertia = 2951.9\n", "",
                       "[vehicle]: missing required key 'yaw_inertia'"},
        ProfileMistake{"bad vehicle parameter", "mass = 1792", "mass = heavy",
                       "[vehicle]: not a number 'mass'"},
        ProfileMistake{"bad protection", "protection = toyota-checksum", "protection = crc",
                       "expected none, toyota-checksum or e2e-p11"},
        ProfileMistake{"no cycle time", "protection = none\ncycle_ms = 12\n\n[message KINEMATICS]",
                       "protection = none\n\n[message KINEMATICS]",
                       "has no GenMsgCycleTime in the DBC"},
        ProfileMistake{"unknown key", "unit = deg\nsign = +1", "unit = deg\nscale = 2\nsign = +1",
                       "unknown key 'scale' in [steering_wheel_angle]"},
        ProfileMistake{"unknown section", "[offsets]", "[offset]", "unknown section [offset]"},
        ProfileMistake{"unknown filter key", "stiffness_uncertainty = 0.1", "adapt = q",
                       "unknown key 'adapt' in [filter] (adapt_noise, input_noise, q_form, q0, r0, "
                       "stiffness_uncertainty, lowest_friction)"},
        ProfileMistake{"bad r0", "stiffness_uncertainty = 0.1", "r0 = 0.0025,0,0.01",
                       "[filter]: r0 '0.0025,0,0.01': expected VX,R,AY, three variances > 0"},
        ProfileMistake{"bad filter value", "stiffness_uncertainty = 0.1",
                       "stiffness_uncertainty = 5%",
                       "[filter]: stiffness_uncertainty '5%': expected a fraction from 0 to 1"},
        ProfileMistake{
            "bad lowest friction", "lowest_friction = 0.4", "lowest_friction = -0.4",
            "[filter]: lowest_friction '-0.4': expected a road friction from 0 (off) to 2"},
        ProfileMistake{"bad input noise", "stiffness_uncertainty = 0.1", "input_noise = 0.1",
                       "input_noise '0.1': expected SD_DELTA,SD_AX, two numbers >= 0"},
        ProfileMistake{"bad rate limit", "unit = deg\nsign = +1",
                       "unit = deg\nsign = +1\nmax_rate = -5",
                       "[steering_wheel_angle]: max_rate '-5': expected a number >= 0 (deg per "
                       "second; 0: not checked)"}),
    mistakeName);

// A quantity's `max_rate`, in its section's unit per second, becomes the loop's rate limit in SI;
// without it the built-in limits stand (vse/app/input_decoder.hpp).
TEST(VehicleProfile, AQuantitysMaxRateSetsItsRateCheck) {
  const vse::app::InputPlausibility built_in;
  VehicleProfile p;
  std::string error;
  ASSERT_TRUE(vse::profile::loadProfile(kRav4Profile, p, error)) << error;
  for (int q = 0; q < vse::app::kQuantityCount; ++q) {
    EXPECT_EQ(p.plausibility.max_rate[q], built_in.max_rate[q]) << q;
  }
  std::string text = readFile(kRav4Profile);
  const std::string steering = "unit = deg\nsign = +1";
  const std::string accel = "signals = ACCEL_X\nunit = m/s^2\nsign = -1";
  ASSERT_NE(text.find(steering), std::string::npos);
  ASSERT_NE(text.find(accel), std::string::npos);
  text.replace(text.find(steering), steering.size(), steering + "\nmax_rate = 1000");
  text.replace(text.find(accel), accel.size(), accel + "\nmax_rate = 400");
  ASSERT_TRUE(vse::profile::parseProfile(text, kRav4Profile, p, error)) << error;
  using vse::app::Quantity;
  EXPECT_DOUBLE_EQ(p.plausibility.max_rate[static_cast<int>(Quantity::kSteeringWheelAngle)],
                   1000.0 * vse::app::kDegToRad);
  EXPECT_EQ(p.plausibility.max_rate[static_cast<int>(Quantity::kLongitudinalAccel)], 400.0);
  EXPECT_EQ(p.plausibility.max_rate[static_cast<int>(Quantity::kYawRate)],
            built_in.max_rate[static_cast<int>(Quantity::kYawRate)])
      << "a quantity the profile gives no max_rate keeps the built-in one";
  EXPECT_EQ(p.plausibility.max_rate[static_cast<int>(Quantity::kLateralAccel)], 0.0);
}

TEST(VehicleProfile, MissingFilesAndSections) {
  VehicleProfile p;
  std::string error;
  EXPECT_FALSE(vse::profile::loadProfile("/nonexistent/car.profile", p, error));
  EXPECT_EQ(error, "/nonexistent/car.profile: cannot read");
  EXPECT_FALSE(vse::profile::parseProfile("dbc = nothere.dbc\n", kRav4Profile, p, error));
  EXPECT_NE(error.find("rav4.profile:1: dbc: "), std::string::npos) << error;
  EXPECT_NE(error.find("nothere.dbc: cannot read"), std::string::npos) << error;
  std::string text = readFile(kRav4Profile);
  text = text.substr(0, text.find("[speed]"));
  EXPECT_FALSE(vse::profile::parseProfile(text, kRav4Profile, p, error));
  EXPECT_NE(error.find("rav4.profile: no [speed] section"), std::string::npos) << error;
}

}  // namespace
