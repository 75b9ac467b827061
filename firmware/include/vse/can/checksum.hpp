// Vendor checksums found on production buses (as opposed to the E2E profile of vse's own
// frames, vse/can/e2e.hpp).
#pragma once

#include <cstdint>

namespace vse::can {

// Toyota's frame checksum (opendbc's toyota_checksum): the last data byte is the sum, mod 256,
// of the frame length, every byte of the CAN id and every other data byte.
inline constexpr std::uint8_t toyotaChecksum(std::uint32_t id, const std::uint8_t* data,
                                             std::uint8_t len) {
  unsigned sum = len;
  for (std::uint32_t v = id; v != 0; v >>= 8) sum += v & 0xFFu;
  for (int i = 0; i + 1 < len; ++i) sum += data[i];
  return static_cast<std::uint8_t>(sum & 0xFFu);
}

inline constexpr bool toyotaChecksumOk(std::uint32_t id, const std::uint8_t* data,
                                       std::uint8_t len) {
  return len > 0 && data[len - 1] == toyotaChecksum(id, data, len);
}

}  // namespace vse::can
