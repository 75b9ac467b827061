// candump log lines: parsing every frame kind can-utils writes, rejecting what is not one, and
// formatting lines that parse back to the same frame.
#include <gtest/gtest.h>

#include <string>

#include "vse/hal/candump.hpp"

namespace {

using vse::hal::CandumpParse;
using vse::hal::CandumpRecord;
using vse::hal::parseCandumpLine;

TEST(Candump, ParsesStandardExtendedRemoteAndErrorFrames) {
  CandumpRecord r;
  ASSERT_EQ(parseCandumpLine("(1436509052.249713) vcan0 123#DEADBEEF\n", r), CandumpParse::kOk);
  EXPECT_EQ(r.timestamp_ns, 1436509052249713000LL);
  EXPECT_EQ(r.interface, "vcan0");
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_EQ(r.frame.len, 4);
  EXPECT_EQ(r.frame.data[0], 0xDE);
  EXPECT_EQ(r.frame.data[3], 0xEF);
  EXPECT_FALSE(r.frame.extended());

  ASSERT_EQ(parseCandumpLine("(0.5) can1 00000101#0011", r), CandumpParse::kOk);
  EXPECT_EQ(r.timestamp_ns, 500000000LL);
  EXPECT_TRUE(r.frame.extended());
  EXPECT_EQ(r.frame.id, 0x101u);

  ASSERT_EQ(parseCandumpLine("(1.000000) vcan0 101#R", r), CandumpParse::kOk);
  EXPECT_TRUE(r.frame.remote());
  ASSERT_EQ(parseCandumpLine("(1.000000) vcan0 20000040#0000000000000000", r), CandumpParse::kOk);
  EXPECT_TRUE(r.frame.error());
  EXPECT_EQ(r.frame.id, 0x40u);

  ASSERT_EQ(parseCandumpLine("(1.000000) vcan0 7FF#", r), CandumpParse::kOk);
  EXPECT_EQ(r.frame.len, 0);
}

TEST(Candump, RejectsWhatIsNotAClassicFrame) {
  CandumpRecord r;
  EXPECT_EQ(parseCandumpLine("", r), CandumpParse::kBlank);
  EXPECT_EQ(parseCandumpLine("# comment", r), CandumpParse::kBlank);
  EXPECT_EQ(parseCandumpLine("(1.0) vcan0 123##1DEAD", r), CandumpParse::kCanFd);
  for (const char* bad :
       {"1.0 vcan0 123#00", "(1.0 vcan0 123#00", "(1.0) vcan0 1234#00", "(1.0) vcan0 800#00",
        "(1.0) vcan0 123#0", "(1.0) vcan0 123#GG", "(x.0) vcan0 123#00",
        "(1.0) vcan0 123#001122334455667788", "(1.0) vcan0", "(1.0)vcan0 123#00"}) {
    EXPECT_EQ(parseCandumpLine(bad, r), CandumpParse::kMalformed) << bad;
  }
}

// Found by TextInputFuzz: a time beyond 2^63 - 1 ns overflowed the nanosecond count (undefined
// behaviour; the replay then saw a negative time).
TEST(Candump, RefusesATimeThatDoesNotFitInNanoseconds) {
  CandumpRecord r;
  ASSERT_EQ(parseCandumpLine("(9223372036.854775) vcan0 123#00", r), CandumpParse::kOk);
  EXPECT_EQ(r.timestamp_ns, 9'223'372'036'854'775'000LL);
  EXPECT_EQ(parseCandumpLine("(9223372036.854776) vcan0 123#00", r), CandumpParse::kMalformed);
  EXPECT_EQ(parseCandumpLine("(17000000000.060000) vcan0 123#00", r), CandumpParse::kMalformed);
  EXPECT_EQ(parseCandumpLine("(99999999999.0) vcan0 123#00", r), CandumpParse::kMalformed);
}

// Also found by it: an interface name with a NUL or a control character was accepted, and a
// line written back from it lost the name. Linux names are at most 15 visible characters.
TEST(Candump, RefusesAnInterfaceNameLinuxWouldNot) {
  CandumpRecord r;
  EXPECT_EQ(parseCandumpLine("(1.0) can-fd_1.x 123#00", r), CandumpParse::kOk);
  EXPECT_EQ(parseCandumpLine(std::string_view("(1.0) \0vcan0 123#00", 20), r),
            CandumpParse::kMalformed);
  EXPECT_EQ(parseCandumpLine("(1.0) vc\x7f"
                             "0 123#00",
                             r),
            CandumpParse::kMalformed);
  EXPECT_EQ(parseCandumpLine("(1.0) a_name_of_16_chars 123#00", r), CandumpParse::kMalformed);
}

TEST(Candump, FormattedLinesParseBackToTheSameFrame) {
  vse::hal::CanFrame frames[4];
  frames[0].id = 0x100;
  frames[0].len = 8;
  for (int i = 0; i < 8; ++i) frames[0].data[i] = static_cast<std::uint8_t>(0x11 * i);
  frames[1].id = 0x1ABCDE;
  frames[1].flags = vse::hal::kFrameExtended;
  frames[1].len = 2;
  frames[1].data[1] = 0xFF;
  frames[2].id = 0x7;
  frames[2].flags = vse::hal::kFrameRemote;
  frames[3].id = vse::hal::kErrorBusOff;
  frames[3].flags = vse::hal::kFrameError;
  frames[3].len = 8;
  for (const auto& f : frames) {
    char line[96];
    const std::size_t n =
        vse::hal::formatCandumpLine(line, sizeof line, 1700000000123456000LL, "vcan0", f);
    ASSERT_GT(n, 0u);
    CandumpRecord r;
    ASSERT_EQ(parseCandumpLine(std::string(line, n), r), CandumpParse::kOk) << line;
    EXPECT_EQ(r.timestamp_ns, 1700000000123456000LL);
    EXPECT_EQ(r.frame.id, f.id);
    EXPECT_EQ(r.frame.flags, f.flags);
    EXPECT_EQ(r.frame.len, f.len);
    for (int i = 0; i < f.len; ++i) EXPECT_EQ(r.frame.data[i], f.data[i]);
  }
  char tiny[8];
  EXPECT_EQ(vse::hal::formatCandumpLine(tiny, sizeof tiny, 0, "vcan0", frames[0]), 0u);
}

}  // namespace
