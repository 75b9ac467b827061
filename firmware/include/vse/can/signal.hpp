// What the DBC says about a frame and its signals, as constexpr tables: tools/dbc/dbc2cpp.py
// generates them from the DBC (build/generated/vse/protocol/*.hpp), the codec reads them.
#pragma once

#include <cstdint>
#include <string_view>

namespace vse::can {

enum class ByteOrder : std::uint8_t {
  kIntel,     // DBC @1: little endian, start bit is the LSB
  kMotorola,  // DBC @0: big endian, start bit is the MSB (DBC "sawtooth" bit numbering)
};

enum class Protection : std::uint8_t {
  kNone,            // no checksum or counter (most of a real car's frames)
  kE2eP11,          // AUTOSAR E2E Profile 11 style: CRC-8 in byte 0, counter in byte 1 low nibble
  kToyotaChecksum,  // Toyota: last byte = (length + id bytes + other data bytes) mod 256
};

inline constexpr std::int16_t kNotMultiplexed = -1;
inline constexpr std::int16_t kMultiplexor = -2;

struct SignalDef {
  std::string_view name;
  std::uint16_t start_bit;
  std::uint8_t length;  // bits, 1..64
  ByteOrder order;
  bool is_signed;
  double factor;  // physical = raw * factor + offset, in the DBC's unit
  double offset;
  double minimum;  // physical range; a decoded value outside it is out of range
  double maximum;
  std::int16_t mux;  // kNotMultiplexed, kMultiplexor, or the multiplexor value it belongs to
  bool has_invalid;  // the DBC names a raw value "SNA" (signal not available)
  std::int64_t invalid_raw;
  std::string_view unit;

  constexpr bool hasRange() const { return minimum < maximum; }
};

struct MessageDef {
  std::string_view name;
  std::uint32_t id;  // 11 or 29 bits, without flags
  bool extended;
  std::uint8_t dlc;
  std::uint16_t cycle_ms;  // GenMsgCycleTime; 0 if the DBC gives none
  Protection protection;
  std::uint16_t data_id;  // E2E data id (E2EDataID attribute)
  const SignalDef* signals;
  std::uint8_t signal_count;

  constexpr const SignalDef& signal(std::uint8_t i) const { return signals[i]; }
};

}  // namespace vse::can
