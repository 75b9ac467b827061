// The replay backend's loading of a candump log: lines that are not frames are skipped and
// counted, a frame or a short run of frames with a damaged time is skipped and counted, a pause
// in the recording is replayed, and a log with a gap of more than a day, or whose clock goes
// back, is refused with the line. A damaged time had held back every later frame, or had the
// periodic loop run a cycle for every 10 ms of the years it claimed (docs/firmware.md, "The
// replay backend").
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "vse/hal/replay_bus.hpp"

namespace {

using vse::hal::ReplayBus;
using vse::hal::ReplayClock;
using vse::hal::ReplayLoadReport;
using vse::hal::RxFrame;

std::string writeLog(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::FILE* f = std::fopen(path.c_str(), "w");
  EXPECT_NE(f, nullptr);
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

// One log loaded into a replay bus.
class ReplayLoad : public ::testing::Test {
 protected:
  bool load(const std::string& name, const std::string& text) {
    path = writeLog(name, text);
    return bus.open(path, "", report, error);
  }
  // The times, ms, of the frames the bus delivers when the clock runs to the end.
  std::vector<std::int64_t> deliveredMs() {
    std::vector<std::int64_t> times;
    RxFrame frames[4];
    while (!bus.endOfInput()) {
      clock.sleepUntil(bus.nextFrameTime());
      const std::size_t n = bus.receive(frames);
      for (std::size_t i = 0; i < n; ++i) times.push_back(frames[i].timestamp_ns / 1'000'000);
    }
    return times;
  }

  ReplayClock clock;
  ReplayBus bus{clock};
  ReplayLoadReport report;
  std::string error;
  std::string path;
};

TEST_F(ReplayLoad, SkipsAndCountsALoneFrameWithADamagedTime) {
  ASSERT_TRUE(load("damaged_time.log",
                   "(1000.000) vcan0 101#00\n"
                   "(1000.010) vcan0 101#00\n"
                   "(9000000000.020) vcan0 101#00\n"  // line 3: damaged
                   "(1000.030) vcan0 101#00\n"
                   "(1000.040) vcan0 101#00\n"))
      << error;
  EXPECT_EQ(report.frames, 4u);
  EXPECT_EQ(report.out_of_sequence, 1u);
  EXPECT_EQ(report.first_out_of_sequence_line, 3u);
  EXPECT_EQ(deliveredMs(), (std::vector<std::int64_t>{1'000'000, 1'000'010, 1'000'030, 1'000'040}));
}

TEST_F(ReplayLoad, SkipsADamagedFirstOrLastFrame) {
  ASSERT_TRUE(load("damaged_ends.log",
                   "(5.000) vcan0 101#00\n"  // 995 s before the rest
                   "(1000.000) vcan0 101#00\n"
                   "(1000.010) vcan0 101#00\n"
                   "(1000.020) vcan0 101#00\n"
                   "(8000000000.000) vcan0 101#00\n"))
      << error;
  EXPECT_EQ(report.out_of_sequence, 2u);
  EXPECT_EQ(report.first_out_of_sequence_line, 1u);
  EXPECT_EQ(clock.now(), 1'000'000'000'000) << "the clock starts at the first frame kept";
  EXPECT_EQ(deliveredMs(), (std::vector<std::int64_t>{1'000'000, 1'000'010, 1'000'020}));
}

TEST_F(ReplayLoad, ReplaysAPauseInTheRecording) {
  // Two stretches 20 minutes apart (say a stop with the logger left on): every frame is kept.
  ASSERT_TRUE(load("pause.log",
                   "(1000.000) vcan0 101#00\n"
                   "(1000.010) vcan0 101#00\n"
                   "(2200.000) vcan0 101#00\n"
                   "(2200.010) vcan0 101#00\n"))
      << error;
  EXPECT_EQ(report.frames, 4u);
  EXPECT_EQ(report.out_of_sequence, 0u);
  EXPECT_EQ(deliveredMs(), (std::vector<std::int64_t>{1'000'000, 1'000'010, 2'200'000, 2'200'010}));
}

TEST_F(ReplayLoad, RefusesALogWithAGapOfMoreThanADay) {
  EXPECT_FALSE(load("two_days.log",
                    "(1000.000) vcan0 101#00\n"
                    "(1000.010) vcan0 101#00\n"
                    "(200000.000) vcan0 101#00\n"  // line 3: 55 h later
                    "(200000.010) vcan0 101#00\n"));
  EXPECT_EQ(error, path +
                       ":3: 55 h after the frame before it: not one recording (split the log "
                       "there)");
  EXPECT_TRUE(bus.endOfInput());
}

// The frames beside a damaged one stay, and a gap after a skipped frame is named by its own line.
TEST_F(ReplayLoad, KeepsTheNeighboursOfADamagedFrameAndNamesALaterGapsLine) {
  EXPECT_FALSE(load("skip_then_gap.log",
                    "(1000.000) vcan0 101#00\n"
                    "(9000000000.000) vcan0 101#00\n"  // line 2: damaged, skipped
                    "(1000.010) vcan0 101#00\n"
                    "(200000.000) vcan0 101#00\n"  // line 4: 55 h later
                    "(200000.010) vcan0 101#00\n"));
  EXPECT_EQ(report.out_of_sequence, 1u) << "only line 2";
  EXPECT_EQ(error.rfind(path + ":4: 55 h after", 0), 0u) << error;
}

// A run of frames whose times are damaged alike (a logger's clock read wrongly for a moment),
// forward or back, after which the recording comes back: skipped and counted. Before session
// 32, only a lone frame was: two lines 1 h ahead in the first 300 of dlc_8s.candump had
// vse-firmware replay the hour (360,051 steps, 2,160,306 output lines), and two at 9e9 s had it
// refuse the log as two recordings.
TEST_F(ReplayLoad, SkipsARunOfFramesWithDamagedTimes) {
  ASSERT_TRUE(load("damaged_run.log",
                   "(1000.000) vcan0 101#00\n"
                   "(1000.010) vcan0 101#00\n"
                   "(4600.020) vcan0 101#00\n"  // lines 3-4: an hour ahead
                   "(4600.030) vcan0 101#00\n"
                   "(1000.040) vcan0 101#00\n"
                   "(5.050) vcan0 101#00\n"  // lines 6-8: 995 s back
                   "(5.060) vcan0 101#00\n"
                   "(9000000000.070) vcan0 101#00\n"
                   "(1000.080) vcan0 101#00\n"
                   "(1000.090) vcan0 101#00\n"))
      << error;
  EXPECT_EQ(report.frames, 5u);
  EXPECT_EQ(report.out_of_sequence, 5u);
  EXPECT_EQ(report.first_out_of_sequence_line, 3u);
  EXPECT_EQ(deliveredMs(),
            (std::vector<std::int64_t>{1'000'000, 1'000'010, 1'000'040, 1'000'080, 1'000'090}));
}

// A run is damaged only if the recording comes back within kReplayDamagedRun frames. Past that,
// a step back of more than a minute is refused: the frames after it would all be due at once.
TEST_F(ReplayLoad, RefusesALogWhoseClockGoesBackOutsideADamagedRun) {
  const auto log = [](std::size_t run) {
    std::string text = "(1000.000) vcan0 101#00\n(1000.010) vcan0 101#00\n";
    for (std::size_t k = 0; k < run; ++k) text += "(4600.000) vcan0 101#00\n";
    return text + "(1000.020) vcan0 101#00\n(1000.030) vcan0 101#00\n";
  };
  ASSERT_TRUE(load("longest_run.log", log(vse::hal::kReplayDamagedRun))) << error;
  EXPECT_EQ(report.out_of_sequence, vse::hal::kReplayDamagedRun);
  EXPECT_EQ(report.frames, 4u);

  EXPECT_FALSE(load("too_long_a_run.log", log(vse::hal::kReplayDamagedRun + 1)));
  EXPECT_EQ(error, path +
                       ":20: 3599 s before the frame before it: the log's clock went back "
                       "(split the log there)");
  EXPECT_TRUE(bus.endOfInput());
}

// A line longer than the loader's buffer is one malformed line, not several pieces, and the
// lines after it keep their numbers.
TEST_F(ReplayLoad, CountsAnOverlongLineOnceAndKeepsTheLineNumbers) {
  // Read in 511-byte pieces, it counted as three malformed lines and moved line 4 to line 6.
  std::string overlong = "(1000.005) vcan0 101#00 ";
  while (overlong.size() < 1500) overlong += "(1000.006) vcan0 102#00 ";
  EXPECT_FALSE(load("overlong.log", "(1000.000) vcan0 101#00\n" + overlong + "\n" +
                                        "(1000.010) vcan0 101#00\n"
                                        "(200000.000) vcan0 101#00\n"  // line 4: 55 h later
                                        "(200000.010) vcan0 101#00\n"));
  EXPECT_EQ(report.malformed_lines, 1u);
  EXPECT_EQ(report.first_bad_line, 2u);
  EXPECT_EQ(error.rfind(path + ":4: 55 h after", 0), 0u) << error;
}

}  // namespace
