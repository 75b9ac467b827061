// The output encoder's diagnostic frame: every counter reaches the bus on its VSE_DIAG page, as
// the DBC names it, modulo 2^24. Decoded with the DBC's tables, as a receiver would.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "vse/app/output_encoder.hpp"
#include "vse/can/codec.hpp"

namespace {

using vse::app::RejectReason;
namespace p = vse::protocol;
namespace d = vse::protocol::vse_diag;

TEST(OutputEncoderDiag, EveryCounterGoesOutOnItsPage) {
  vse::app::FrameCounters c;
  c.received = 101;
  c.accepted = 102;
  for (int r = 0; r < static_cast<int>(RejectReason::kCount); ++r) {
    c.rejected[r] = 201 + static_cast<std::uint32_t>(r);
  }
  c.lost = 301;
  c.stale_events = 302;
  c.missed_deadlines = 303;
  c.skipped_cycles = 304;
  c.send_dropped = 305;
  c.timeout_steps = 306;
  c.late_triggers = (1u << 24) + 307;  // goes out as 307
  vse::hal::BusStatus bus;
  bus.rx_overflow = 401;
  bus.bus_errors = 402;
  bus.reopens = 403;
  auto rejected = [&](RejectReason r) { return c.rejectedFor(r); };
  struct Expected {
    std::uint8_t signal;
    std::uint32_t value;
  };
  const Expected expected[] = {
      {d::kRxFrames, c.received},
      {d::kRxAccepted, c.accepted},
      {d::kRejectedCrc, rejected(RejectReason::kCrc)},
      {d::kRejectedLength, rejected(RejectReason::kLength)},
      {d::kRejectedRepeated, rejected(RejectReason::kRepeated)},
      {d::kRejectedSequence, rejected(RejectReason::kSequence)},
      {d::kRejectedInvalid, rejected(RejectReason::kInvalid)},
      {d::kRejectedRange, rejected(RejectReason::kRange)},
      {d::kRejectedUnknownId, rejected(RejectReason::kUnknownId)},
      {d::kRejectedExtended, rejected(RejectReason::kExtended)},
      {d::kRejectedRemote, rejected(RejectReason::kRemote)},
      {d::kRejectedErrorFrame, rejected(RejectReason::kErrorFrame)},
      {d::kLostFrames, c.lost},
      {d::kStaleEvents, c.stale_events},
      {d::kMissedDeadlines, c.missed_deadlines},
      {d::kSkippedCycles, c.skipped_cycles},
      {d::kTxDropped, c.send_dropped},
      {d::kRxOverflow, bus.rx_overflow},
      {d::kBusErrors, bus.bus_errors},
      {d::kBusReopens, bus.reopens},
      {d::kRejectedRate, rejected(RejectReason::kRate)},
      {d::kRejectedFlood, rejected(RejectReason::kFlood)},
      {d::kTimeoutSteps, c.timeout_steps},
      {d::kLateTriggers, 307},
  };
  // Every multiplexed signal of the DBC's VSE_DIAG is in the table: CRC, Counter and Page aside.
  ASSERT_EQ(std::size(expected) + 3, p::kVseDiag.signal_count);

  vse::app::OutputEncoder encoder;
  const vse::app::BasicEstimateSnapshot<double> snapshot;
  std::set<int> pages;
  std::set<int> checked;
  for (int k = 0; k < vse::app::kDiagPages; ++k) {
    vse::hal::CanFrame frames[vse::app::kOutputFrames];
    encoder.encode(snapshot, c, bus, frames);
    const vse::hal::CanFrame* diag = nullptr;
    for (const auto& f : frames) {
      if (f.id == p::kVseDiag.id) diag = &f;
    }
    ASSERT_NE(diag, nullptr);
    const int page =
        static_cast<int>(vse::can::decode(diag->data, p::kVseDiag.signal(d::kPage)).value);
    pages.insert(page);
    for (const Expected& e : expected) {
      if (p::kVseDiag.signal(e.signal).mux != page) continue;
      const auto v = vse::can::decode(diag->data, p::kVseDiag.signal(e.signal));
      EXPECT_EQ(v.status, vse::can::DecodeStatus::kOk) << p::kVseDiag.signal(e.signal).name;
      EXPECT_EQ(v.value, static_cast<double>(e.value)) << p::kVseDiag.signal(e.signal).name;
      checked.insert(e.signal);
    }
  }
  EXPECT_EQ(pages.size(), static_cast<std::size_t>(vse::app::kDiagPages));
  EXPECT_EQ(checked.size(), std::size(expected));
}

}  // namespace
