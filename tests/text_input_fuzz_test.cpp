// Mutation fuzzing of every parser of text a user hands vse: a car's DBC, a vehicle profile, a
// vehicle file, a sensor log, a manoeuvre profile, candump lines and logs, and the tunables'
// values. Each seed (a file the project ships) is mutated many times by a seeded generator
// (bytes replaced, spans deleted or repeated, tokens that parsers trip on inserted, the text cut
// short) and parsed. The parser must return; a refusal must say what and where; what it accepts
// must be well-formed (a DBC's signals decode without leaving the frame's 8 bytes, a sensor log's
// times increase, a frame fits its 8 bytes). Under the sanitize preset ASan and UBSan watch every
// parse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "maneuver.hpp"
#include "sensor_log.hpp"
#include "vse/can/codec.hpp"
#include "vse/estimator/tunable_options.hpp"
#include "vse/hal/candump.hpp"
#include "vse/hal/replay_bus.hpp"
#include "vse/model/vehicle_file.hpp"
#include "vse/profile/dbc_file.hpp"
#include "vse/profile/vehicle_profile.hpp"

namespace {

const std::string kRoot = VSE_SOURCE_DIR;
const std::string kRav4Dir = kRoot + "/firmware/profiles/toyota-rav4";

std::string readFile(const std::string& path) {
  std::string text, error;
  EXPECT_TRUE(vse::profile::readTextFile(path, text, error)) << error;
  return text;
}

// The first `lines` lines of a text.
std::string head(const std::string& text, int lines) {
  std::size_t at = 0;
  for (int i = 0; i < lines && at != std::string::npos; ++i) at = text.find('\n', at + 1);
  return at == std::string::npos ? text : text.substr(0, at + 1);
}

// A small deterministic generator (xorshift64*), the same sequence on every platform, so that a
// failing mutant is the same one everywhere.
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}

  std::string mutate(const std::string& seed) {
    std::string s = seed;
    const int edits = 1 + static_cast<int>(below(4));
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = s.empty() ? 0 : below(s.size());
      switch (below(6)) {
        case 0:  // one byte replaced by any byte
          if (!s.empty()) s[at] = static_cast<char>(below(256));
          break;
        case 1:  // one byte replaced by a character the formats give meaning to
          if (!s.empty()) s[at] = kSyntax[below(sizeof kSyntax - 1)];
          break;
        case 2:  // a span deleted
          s.erase(at, 1 + below(24));
          break;
        case 3: {  // a span repeated (a line given twice, a signal defined twice)
          const std::string span = s.substr(at, 1 + below(80));
          s.insert(at, span);
          break;
        }
        case 4:  // a token inserted
          s.insert(at, kTokens[below(std::size(kTokens))]);
          break;
        default:  // the text cut short
          if (below(4) == 0) s.resize(at);
          break;
      }
    }
    return s;
  }

 private:
  static constexpr char kSyntax[] = "=#[]|@():;,\"+-.eE0129xX \t\n\r";
  static constexpr std::string_view kTokens[] = {
      "1e309",
      "-1e309",
      "nan",
      "inf",
      "-0",
      "4294967296",
      "99999999999999999999999999",
      "0x1F",
      "-2147483649",
      "1e-320",
      std::string_view("\0", 1),
      "\xff\xfe",
      "\r\n",
      "\n\n",
      "BO_ 4095 X: 9 N\n",
      " SG_ S : 63|64@0- (0,0) [1|0] \"\" N\n",
      "BA_ \"GenMsgCycleTime\" ",
      "VAL_ 1 S 65535 \"SNA\" ;\n",
      "[filter]\n",
      "[vehicle]\n",
      "lowest_friction = ",
      "mass = 0\n",
      "cf = -1\n",
      ",,,,",
      ",nan",
      "(1.5) vcan0 7FF#",
      "##1",
      "#R",
  };

  std::uint64_t next() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 0x2545F4914F6CDD1Dull;
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

  std::uint64_t state_;
};

// What an accepted DBC must be: every signal inside its frame, decodable on any payload.
void expectWellFormed(const vse::profile::DbcFile& dbc, const std::string& mutant) {
  const std::uint8_t ones[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  const std::uint8_t mixed[8] = {0xA5, 0x5A, 0x00, 0xFF, 0x81, 0x7E, 0x01, 0x80};
  for (const auto& m : dbc.messages) {
    EXPECT_LE(m.dlc, 8) << m.name << " in\n" << mutant;
    for (const auto& s : m.signals) {
      ASSERT_GE(s.def.length, 1) << s.name;
      ASSERT_LE(s.def.length, 64) << s.name;
      EXPECT_TRUE(std::isfinite(s.def.factor) && s.def.factor != 0.0) << s.name;
      EXPECT_TRUE(std::isfinite(s.def.offset)) << s.name;
      (void)vse::can::decode(ones, s.def);
      (void)vse::can::decode(mixed, s.def);
    }
  }
}

TEST(TextInputFuzz, DbcParserRefusesOrAcceptsWellFormedDefinitions) {
  const std::string seeds[] = {readFile(kRav4Dir + "/toyota_new_mc_pt_generated.dbc"),
                               readFile(kRoot + "/firmware/protocol/vse.dbc")};
  int refused = 0, accepted = 0;
  for (int which = 0; which < 2; ++which) {
    ASSERT_FALSE(seeds[which].empty());
    Mutator mutator(100 + which);
    for (int i = 0; i < 2000; ++i) {
      const std::string mutant = mutator.mutate(seeds[which]);
      vse::profile::DbcFile dbc;
      std::string error;
      if (vse::profile::parseDbc(mutant, "fuzz.dbc", dbc, error)) {
        ++accepted;
        expectWellFormed(dbc, mutant);
      } else {
        ++refused;
        EXPECT_EQ(error.rfind("fuzz.dbc:", 0), 0u) << "names the file and line: " << error;
      }
    }
  }
  std::printf("DBC: %d refused, %d accepted\n", refused, accepted);
  // Both outcomes occur, or the mutations test only one path.
  EXPECT_GT(refused, 400);
  EXPECT_GT(accepted, 400);
}

TEST(TextInputFuzz, ProfileParserRefusesWithFileAndLineOrAcceptsAUsableProfile) {
  const std::string path = kRav4Dir + "/rav4.profile";
  const std::string seed = readFile(path);
  ASSERT_FALSE(seed.empty());
  Mutator mutator(7);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 3000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    vse::profile::VehicleProfile p;
    std::string error;
    if (vse::profile::parseProfile(mutant, path, p, error)) {
      ++accepted;
      EXPECT_GE(p.protocol.message_count, 1);
      EXPECT_LE(p.protocol.message_count, vse::app::kMaxInputMessages);
      EXPECT_GT(p.vehicle.mass, 0.0);
      EXPECT_TRUE(std::isfinite(p.vehicle.mass));
    } else {
      ++refused;
      EXPECT_NE(error.find("rav4.profile"), std::string::npos) << "names the file: " << error;
    }
  }
  std::printf("profile: %d refused, %d accepted\n", refused, accepted);
  EXPECT_GT(refused, 300);
  EXPECT_GT(accepted, 300);
}

TEST(TextInputFuzz, VehicleFileParserRefusesWithALineOrAcceptsPhysicalValues) {
  const std::string seed = readFile(kRoot + "/tests/data/sedan_vehicle.txt");
  ASSERT_FALSE(seed.empty());
  Mutator mutator(11);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    vse::model::VehicleParams v = vse::model::paperVehicle();
    const vse::model::VehicleFileResult r = vse::model::parseVehicleFile(mutant, v);
    if (r.ok()) {
      ++accepted;
      for (double x : {v.mass, v.yaw_inertia, v.lf, v.lr}) {
        EXPECT_TRUE(std::isfinite(x) && x > 0.0) << mutant;
      }
    } else {
      ++refused;
      EXPECT_STRNE(vse::model::describe(r.error), "?");
      const bool whole_file = r.error == vse::model::VehicleFileError::kMissingKey ||
                              r.error == vse::model::VehicleFileError::kIncompleteStiffness;
      EXPECT_EQ(r.line > 0, !whole_file) << "a line's error names its line:\n" << mutant;
    }
  }
  std::printf("vehicle: %d refused, %d accepted\n", refused, accepted);
  EXPECT_GT(refused, 2000);
  EXPECT_GT(accepted, 2000);
}

TEST(TextInputFuzz, SensorLogParserRefusesWithALineOrAcceptsIncreasingTimes) {
  const std::string seed = head(readFile(kRoot + "/tests/data/example_sine.csv"), 60);
  ASSERT_FALSE(seed.empty());
  Mutator mutator(13);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    vse::tools::SensorLog log;
    vse::tools::ParseError error;
    if (vse::tools::parseSensorLog(mutant, log, error)) {
      ++accepted;
      for (std::size_t k = 0; k < log.rows.size(); ++k) {
        ASSERT_TRUE(std::isfinite(log.rows[k].t)) << "row " << k;
        if (k > 0) {
          ASSERT_GT(log.rows[k].t, log.rows[k - 1].t) << "row " << k;
        }
        EXPECT_EQ(log.rows[k].extra.size(), log.extra_columns.size());
      }
    } else {
      ++refused;
      EXPECT_FALSE(error.message.empty());
    }
  }
  std::printf("log: %d refused, %d accepted\n", refused, accepted);
  EXPECT_GT(refused, 1000);
  EXPECT_GT(accepted, 1000);
}

TEST(TextInputFuzz, ManoeuvreProfileParserRefusesWithALineOrGivesFiniteInputs) {
  const std::string seed =
      "t,delta,ax\n# a step steer with braking\n0,0,0\n1,0,0.5\n1.2,0.02,0\n4,0.02,-2\n"
      "6,0.0,-0.5\n8.5,-0.01,0\n10,0,0\n";
  Mutator mutator(19);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    vse::tools::Maneuver m;
    std::string error;
    if (vse::tools::Maneuver::fromCsv(mutant, m, error)) {
      ++accepted;
      for (double t : {-1.0, 0.0, 0.7, 1.1, 3.0, 9.99, 10.0, 1e3}) {
        const vse::tools::DriverInput u = m.at(t);
        ASSERT_TRUE(std::isfinite(u.delta) && std::isfinite(u.ax)) << "t " << t << " in\n"
                                                                   << mutant;
      }
    } else {
      ++refused;
      EXPECT_FALSE(error.empty());
    }
  }
  std::printf("manoeuvre: %d refused, %d accepted\n", refused, accepted);
  EXPECT_GT(refused, 1000);
  EXPECT_GT(accepted, 1000);
}

// The tunables' values, from a command line or a profile's [filter]: a refused value changes
// nothing and names what the option takes; an accepted one gives the filter values in range.
TEST(TextInputFuzz, TunableValuesAreRefusedWithTheirFormOrAppliedInRange) {
  const std::pair<std::string_view, std::string> seeds[] = {
      {"--adapt-noise", "both"},     {"--input-noise", "0.0001,0.1"},
      {"--q-form", "diagonal"},      {"--q0", "0.0001,1e-05,1e-05,25000,25000"},
      {"--r0", "0.0025,1e-05,0.01"}, {"--stiffness-uncertainty", "0.05"},
      {"--lowest-friction", "0.4"}};
  Mutator mutator(23);
  int refused = 0, accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto& [option, value] = seeds[static_cast<std::size_t>(i) % std::size(seeds)];
    const std::string mutant = mutator.mutate(value);
    vse::estimator::TunableOptions o;
    if (const char* form = o.parse(option, mutant)) {
      ++refused;
      EXPECT_NE(std::string_view(form), "") << option;
      vse::estimator::FilterConfig untouched, c;
      o.applyTo(c);
      EXPECT_EQ(c.input_noise, untouched.input_noise) << option << " " << mutant;
      EXPECT_EQ(c.q0, untouched.q0) << option << " " << mutant;
      EXPECT_EQ(c.r0, untouched.r0) << option << " " << mutant;
      EXPECT_EQ(c.stiffness_uncertainty, untouched.stiffness_uncertainty);
      EXPECT_EQ(c.lowest_friction, untouched.lowest_friction);
    } else {
      ++accepted;
      vse::estimator::FilterConfig c;
      o.applyTo(c);
      for (double x : c.input_noise) EXPECT_TRUE(std::isfinite(x) && x >= 0.0) << mutant;
      for (double x : c.q0) EXPECT_TRUE(std::isfinite(x) && x >= 0.0) << mutant;
      for (double x : c.r0) EXPECT_TRUE(std::isfinite(x) && x > 0.0) << mutant;
      EXPECT_TRUE(c.stiffness_uncertainty >= 0.0 && c.stiffness_uncertainty <= 1.0) << mutant;
      EXPECT_TRUE(c.lowest_friction >= 0.0 && c.lowest_friction <= 2.0) << mutant;
    }
  }
  std::printf("tunables: %d refused, %d accepted\n", refused, accepted);
  EXPECT_GT(refused, 2000);
  EXPECT_GT(accepted, 1000);
}

TEST(TextInputFuzz, ReplayLoaderDeliversEveryFrameItLoadsWithNoGapBeyondADay) {
  const std::string seed = head(readFile(kRoot + "/tests/data/dlc_8s.candump"), 200);
  ASSERT_FALSE(seed.empty());
  const std::string path = ::testing::TempDir() + "fuzz_replay.candump";
  Mutator mutator(29);
  int refused = 0, loaded = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(mutant.data(), 1, mutant.size(), f);
    std::fclose(f);
    vse::hal::ReplayClock clock;
    vse::hal::ReplayBus bus(clock);
    vse::hal::ReplayLoadReport report;
    std::string error;
    if (!bus.open(path, "", report, error)) {
      ++refused;
      EXPECT_EQ(error.rfind(path + ":", 0), 0u) << error;
      continue;
    }
    ++loaded;
    // Every frame is delivered, none more than a day after the one before it, nor more than a
    // minute before it.
    vse::hal::RxFrame frames[8];
    std::size_t delivered = 0;
    std::int64_t last = clock.now(), previous = clock.now();
    while (!bus.endOfInput()) {
      clock.sleepUntil(bus.nextFrameTime());
      const std::size_t n = bus.receive(frames);
      ASSERT_GT(n, 0u);
      for (std::size_t k = 0; k < n; ++k) {
        EXPECT_LE(frames[k].timestamp_ns - last, vse::hal::kReplayMaxGapNs);
        EXPECT_GE(frames[k].timestamp_ns - previous, -vse::hal::kReplayOutlierNs);
        last = std::max(last, frames[k].timestamp_ns);
        previous = frames[k].timestamp_ns;
      }
      delivered += n;
    }
    EXPECT_EQ(delivered, report.frames);
  }
  std::printf("replay: %d refused, %d loaded\n", refused, loaded);
  EXPECT_GT(loaded, 500);
}

TEST(TextInputFuzz, CandumpLineParserClassifiesEveryLineAndFramesFitEightBytes) {
  const std::string seed = head(readFile(kRoot + "/tests/data/dlc_8s.candump"), 40);
  ASSERT_FALSE(seed.empty());
  Mutator mutator(17);
  int counts[4] = {};
  for (int i = 0; i < 20000; ++i) {
    const std::string mutant = mutator.mutate(seed);
    std::string_view rest = mutant;
    while (!rest.empty()) {
      const std::size_t end = rest.find('\n');
      const std::string_view line = rest.substr(0, end);
      rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
      vse::hal::CandumpRecord r;
      const vse::hal::CandumpParse verdict = vse::hal::parseCandumpLine(line, r);
      ++counts[static_cast<int>(verdict)];
      if (verdict == vse::hal::CandumpParse::kOk) {
        ASSERT_LE(r.frame.len, 8) << line;
        EXPECT_FALSE(r.interface.empty()) << line;
        // What was accepted is a frame: written back as a line, it parses to the same frame.
        char buf[128];
        const std::size_t n =
            vse::hal::formatCandumpLine(buf, sizeof buf, r.timestamp_ns, r.interface, r.frame);
        ASSERT_GT(n, 0u) << line;
        vse::hal::CandumpRecord back;
        ASSERT_EQ(vse::hal::parseCandumpLine(std::string_view(buf, n), back),
                  vse::hal::CandumpParse::kOk)
            << line << " -> " << std::string_view(buf, n);
        // candump writes microseconds; a line may give up to nanoseconds.
        EXPECT_EQ(back.timestamp_ns, r.timestamp_ns / 1000 * 1000) << line;
        EXPECT_EQ(back.frame.id, r.frame.id) << line;
        EXPECT_EQ(back.frame.flags, r.frame.flags) << line;
        ASSERT_EQ(back.frame.len, r.frame.len) << line;
        for (int b = 0; b < r.frame.len; ++b) EXPECT_EQ(back.frame.data[b], r.frame.data[b]);
      }
    }
  }
  std::printf("candump: %d ok, %d blank, %d malformed, %d fd\n", counts[0], counts[1], counts[2],
              counts[3]);
  EXPECT_GT(counts[static_cast<int>(vse::hal::CandumpParse::kOk)], 100000);
  EXPECT_GT(counts[static_cast<int>(vse::hal::CandumpParse::kMalformed)], 10000);
}

}  // namespace
