// A CAN bus that replays a candump log and writes what is sent as another candump log, on a
// virtual clock: nothing waits, so a replay runs as fast as the machine allows and gives the
// same output every time. The log is read into memory when it is opened (start-up); receive
// and send do not allocate.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "vse/hal/can_bus.hpp"
#include "vse/hal/candump.hpp"

namespace vse::hal {

// Virtual time, ns on the log's clock: sleepUntil jumps to the deadline.
class ReplayClock {
 public:
  std::int64_t now() const { return now_; }
  void sleepUntil(std::int64_t t) {
    if (t > now_) now_ = t;
  }
  void set(std::int64_t t) { now_ = t; }

 private:
  std::int64_t now_ = 0;
};

struct ReplayLoadReport {
  std::size_t frames = 0;
  std::size_t skipped_other_interface = 0;
  std::size_t malformed_lines = 0;  // also counts CAN FD lines
  std::size_t first_bad_line = 0;   // 1-based, 0 if none
  // Frames with a damaged time, skipped (kReplayOutlierNs): such a time would hold back every
  // later frame, or have the loop run through the years it claims.
  std::size_t out_of_sequence = 0;
  std::size_t first_out_of_sequence_line = 0;
};

// A run of up to kReplayDamagedRun frames this far from the frame before it, after which the
// recording comes back to that frame's time, has damaged times and is skipped (the first and
// the last frame: one frame this far from its one neighbour, which agrees with the next). A gap
// this long that the recording does not come back from is a pause in it and is replayed.
inline constexpr std::int64_t kReplayOutlierNs = 60'000'000'000;
inline constexpr std::size_t kReplayDamagedRun = 16;
// A longer gap is refused with the whole log: a periodic loop would run a cycle for every 10 ms
// of it. So is a step back of more than kReplayOutlierNs that is not a damaged run: the frames
// after it would all be due at once. Split such a log there.
inline constexpr std::int64_t kReplayMaxGapNs = 86'400'000'000'000;

class ReplayBus {
 public:
  explicit ReplayBus(ReplayClock& clock) : clock_(clock) {}

  // Reads the whole log (frames of `interface` only, or all if it is empty) and sets the clock
  // to the first frame's time. False (with `error`) if the file cannot be read, if two frames
  // are more than kReplayMaxGapNs apart, or if the time goes back by more than kReplayOutlierNs.
  bool open(const std::string& path, const std::string& interface, ReplayLoadReport& report,
            std::string& error);
  // Where sent frames go (candump format, stamped with the virtual clock), and the interface
  // name the lines carry; nullptr discards them.
  void setOutput(std::FILE* out, std::string interface) {
    out_ = out;
    out_interface_ = std::move(interface);
  }

  std::size_t receive(std::span<RxFrame> out) {
    std::size_t n = 0;
    while (n < out.size() && next_ < frames_.size() &&
           frames_[next_].timestamp_ns <= clock_.now()) {
      out[n++] = frames_[next_++];
    }
    return n;
  }
  SendResult send(const CanFrame& f);
  // The clock jumps to the next frame's time, or to the deadline if that comes first: a loop that
  // steps on a frame's arrival sends at the frame's time, as it would live, waiting on the bus.
  bool waitForFrame(std::int64_t deadline_ns) {
    const bool pending = next_ < frames_.size() && frames_[next_].timestamp_ns <= deadline_ns;
    clock_.sleepUntil(pending ? frames_[next_].timestamp_ns : deadline_ns);
    return pending;
  }
  BusStatus status() const { return {}; }
  bool endOfInput() const { return next_ >= frames_.size(); }
  // Time of the next frame to deliver (the last frame's time at the end).
  std::int64_t nextFrameTime() const {
    return frames_.empty() ? 0 : frames_[next_ < frames_.size() ? next_ : next_ - 1].timestamp_ns;
  }

 private:
  // Drops the lone frames with a damaged time, and their entries in linenos.
  void dropOutOfSequence(std::vector<std::size_t>& linenos, ReplayLoadReport& report);

  ReplayClock& clock_;
  std::vector<RxFrame> frames_;
  std::size_t next_ = 0;
  std::FILE* out_ = nullptr;
  std::string out_interface_ = "vcan0";
};

static_assert(WaitableBus<ReplayBus>);
static_assert(Clock<ReplayClock>);

}  // namespace vse::hal
