#include "vse/hal/replay_bus.hpp"

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace vse::hal {

bool ReplayBus::open(const std::string& path, const std::string& interface,
                     ReplayLoadReport& report, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  report = {};
  frames_.clear();
  next_ = 0;
  char line[512];
  std::size_t lineno = 0;
  std::vector<std::size_t> linenos;  // of each frame, for the report
  while (std::fgets(line, sizeof line, f) != nullptr) {
    ++lineno;
    // Longer than any candump line (a CAN FD one is under 200 characters): one malformed line,
    // its rest skipped, so that its pieces are not parsed as lines and later lines keep their
    // numbers.
    const std::size_t length = std::strlen(line);
    const bool too_long = length == sizeof line - 1 && line[length - 1] != '\n';
    if (too_long) {
      for (int c = std::fgetc(f); c != EOF && c != '\n'; c = std::fgetc(f)) {
      }
    }
    CandumpRecord r;
    const CandumpParse p = too_long ? CandumpParse::kMalformed : parseCandumpLine(line, r);
    if (p == CandumpParse::kBlank) continue;
    if (p != CandumpParse::kOk) {
      ++report.malformed_lines;
      if (report.first_bad_line == 0) report.first_bad_line = lineno;
      continue;
    }
    if (!interface.empty() && r.interface != interface) {
      ++report.skipped_other_interface;
      continue;
    }
    frames_.push_back({r.frame, r.timestamp_ns});
    linenos.push_back(lineno);
  }
  std::fclose(f);
  dropOutOfSequence(linenos, report);
  for (std::size_t i = 1; i < frames_.size(); ++i) {
    const std::int64_t gap = frames_[i].timestamp_ns - frames_[i - 1].timestamp_ns;
    if (gap > kReplayMaxGapNs || gap < -kReplayOutlierNs) {
      const std::string where = path + ":" + std::to_string(linenos[i]) + ": ";
      error = gap > 0 ? where + std::to_string(gap / 3'600'000'000'000) +
                            " h after the frame before it: not one recording (split the log there)"
                      : where + std::to_string(-gap / 1'000'000'000) +
                            " s before the frame before it: the log's clock went back (split the "
                            "log there)";
      frames_.clear();
      return false;
    }
  }
  report.frames = frames_.size();
  if (!frames_.empty()) clock_.set(frames_.front().timestamp_ns);
  return true;
}

void ReplayBus::dropOutOfSequence(std::vector<std::size_t>& linenos, ReplayLoadReport& report) {
  const std::size_t n = frames_.size();
  if (n < 2) return;
  auto far = [this](std::size_t a, std::size_t b) {
    const std::int64_t d = frames_[a].timestamp_ns - frames_[b].timestamp_ns;
    return d > kReplayOutlierNs || d < -kReplayOutlierNs;
  };
  std::vector<RxFrame> kept;
  std::vector<std::size_t> kept_lines;  // linenos stays parallel to frames_
  kept.reserve(n);
  kept_lines.reserve(n);
  auto drop = [&](std::size_t i) {
    ++report.out_of_sequence;
    if (report.first_out_of_sequence_line == 0) report.first_out_of_sequence_line = linenos[i];
  };
  // The first and the last frame are damaged when far from their one neighbour, which agrees
  // with the next: a longer run at an end cannot be told from a pause in the recording.
  const bool first_damaged = n > 2 && far(0, 1) && !far(1, 2);
  const bool last_damaged = n > 2 && far(n - 1, n - 2) && !far(n - 2, n - 3);
  std::size_t i = 0;
  if (first_damaged) drop(i++);
  const std::size_t end = last_damaged ? n - 1 : n;
  // Between them, a run of up to kReplayDamagedRun frames far from the last frame kept is
  // damaged when the frame after it agrees with that one again: a recording does not go back.
  // A run the recording does not come back from is a pause (or a second recording: refused
  // below when over a day), and is kept.
  std::size_t last = n;  // the last frame kept (n: none yet)
  while (i < end) {
    std::size_t run = 0;
    if (last < n && far(i, last)) {
      for (std::size_t j = i + 1; j < end && j <= i + kReplayDamagedRun; ++j) {
        if (!far(j, last)) {
          run = j - i;
          break;
        }
      }
    }
    if (run > 0) {
      for (const std::size_t stop = i + run; i < stop; ++i) drop(i);
      continue;
    }
    kept.push_back(frames_[i]);
    kept_lines.push_back(linenos[i]);
    last = i++;
  }
  if (last_damaged) drop(n - 1);
  frames_ = std::move(kept);
  linenos = std::move(kept_lines);
}

SendResult ReplayBus::send(const CanFrame& f) {
  if (out_ == nullptr) return SendResult::kSent;
  char line[96];
  const std::size_t n = formatCandumpLine(line, sizeof line, clock_.now(), out_interface_, f);
  if (n == 0) return SendResult::kDropped;
  line[n] = '\n';
  return std::fwrite(line, 1, n + 1, out_) == n + 1 ? SendResult::kSent : SendResult::kDropped;
}

}  // namespace vse::hal
