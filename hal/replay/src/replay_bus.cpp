#include "vse/hal/replay_bus.hpp"

#include <cerrno>
#include <cstring>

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
  while (std::fgets(line, sizeof line, f) != nullptr) {
    ++lineno;
    CandumpRecord r;
    const CandumpParse p = parseCandumpLine(line, r);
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
  }
  std::fclose(f);
  report.frames = frames_.size();
  if (!frames_.empty()) clock_.set(frames_.front().timestamp_ns);
  return true;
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
