// can-utils candump log lines, heap-free: "(1436509052.249713) vcan0 123#DEADBEEF".
// Standard ids have 3 hex digits, extended 8; "#R" is a remote frame; an 8-digit id with
// CAN_ERR_FLAG (0x20000000) is an error frame; "##" (CAN FD) is not a classic frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vse/hal/can_frame.hpp"

namespace vse::hal {

inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;
inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;

struct CandumpRecord {
  std::int64_t timestamp_ns = 0;  // the log's clock (CLOCK_REALTIME for a live candump)
  std::string_view interface;     // points into the parsed line
  CanFrame frame;
};

enum class CandumpParse : std::uint8_t {
  kOk,
  kBlank,      // empty or comment line
  kMalformed,  // not a candump line
  kCanFd,      // a CAN FD frame ("##"), which classic CAN cannot carry
};

CandumpParse parseCandumpLine(std::string_view line, CandumpRecord& out);

// Formats one line (no newline) into buf; returns its length, or 0 if buf is too small.
std::size_t formatCandumpLine(char* buf, std::size_t size, std::int64_t timestamp_ns,
                              std::string_view interface, const CanFrame& f);

}  // namespace vse::hal
