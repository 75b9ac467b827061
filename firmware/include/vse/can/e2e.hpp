// AUTOSAR E2E Profile 11-style protection (NOTES section 8): CRC-8 with the SAE J1850
// polynomial 0x1D and the profile's effective init 0x00 / xorout 0x00, over the data id (low
// byte, then high byte) and the payload without the CRC byte; the CRC goes in byte 0 and a
// 4-bit alive counter (0..14, 15 invalid) in the low nibble of byte 1.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace vse::can {

namespace detail {
inline constexpr std::array<std::uint8_t, 256> makeCrc8Table(std::uint8_t poly) {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    auto c = static_cast<std::uint8_t>(i);
    for (int b = 0; b < 8; ++b) {
      c = static_cast<std::uint8_t>((c & 0x80u) != 0 ? (c << 1) ^ poly : c << 1);
    }
    t[i] = c;
  }
  return t;
}
inline constexpr auto kCrc8J1850Table = makeCrc8Table(0x1D);
}  // namespace detail

// CRC-8 SAE J1850 polynomial, not reflected; init and final xor are the caller's (the J1850
// standard uses 0xFF/0xFF, check 0x4B; E2E Profile 11 effectively 0x00/0x00, check 0x37).
inline constexpr std::uint8_t crc8J1850(const std::uint8_t* data, std::size_t n,
                                        std::uint8_t init = 0x00) {
  std::uint8_t crc = init;
  for (std::size_t i = 0; i < n; ++i) crc = detail::kCrc8J1850Table[crc ^ data[i]];
  return crc;
}

inline constexpr std::uint8_t kE2eCounterModulo = 15;  // counter 0..14; 15 is invalid

inline constexpr std::uint8_t e2eCrc(std::uint16_t data_id, const std::uint8_t* frame,
                                     std::size_t len) {
  const auto& t = detail::kCrc8J1850Table;
  // The data id, low byte then high byte, from init 0x00 (t[0 ^ low] = t[low]).
  std::uint8_t crc = t[t[data_id & 0xFFu] ^ (data_id >> 8)];
  if (len == 8) {
    // A classic 8-byte frame, every frame of vse's protocol (nine a cycle), unrolled.
    crc = t[crc ^ frame[1]];
    crc = t[crc ^ frame[2]];
    crc = t[crc ^ frame[3]];
    crc = t[crc ^ frame[4]];
    crc = t[crc ^ frame[5]];
    crc = t[crc ^ frame[6]];
    crc = t[crc ^ frame[7]];
    return crc;
  }
  return len > 1 ? crc8J1850(frame + 1, len - 1, crc) : crc;
}

// Sender side: writes the counter and then the CRC into a frame whose payload is filled in.
inline constexpr void e2eProtect(std::uint16_t data_id, std::uint8_t counter, std::uint8_t* frame,
                                 std::size_t len) {
  frame[1] = static_cast<std::uint8_t>((frame[1] & 0xF0u) | (counter & 0x0Fu));
  frame[0] = e2eCrc(data_id, frame, len);
}

enum class E2eStatus : std::uint8_t {
  kOk,
  kOkSomeLost,     // counter jumped by 2..max_delta: data is good, frames were lost
  kRepeated,       // same counter as the last good frame
  kWrongSequence,  // counter jumped by more than max_delta (the receiver resynchronises)
  kError,          // CRC, length or counter value 15
  kNoNewData,      // nothing received within the deadline (the application decides that)
  kNotAvailable,   // no frame yet
};

inline constexpr bool e2eAccepted(E2eStatus s) {
  return s == E2eStatus::kOk || s == E2eStatus::kOkSomeLost;
}

// Receiver state of one protected message.
class E2eReceiver {
 public:
  explicit constexpr E2eReceiver(std::uint8_t max_delta = 3) : max_delta_(max_delta) {}

  struct Result {
    E2eStatus status;
    std::uint8_t lost;  // frames lost before this one (kOkSomeLost)
  };

  // Inlined by force into the input decoder, its one caller (InputDecoder::plausibleRate says why).
  [[gnu::always_inline]] constexpr Result check(std::uint16_t data_id, const std::uint8_t* frame,
                                                std::size_t len, std::size_t expected_len) {
    if (len != expected_len || len < 2) return {E2eStatus::kError, 0};
    const std::uint8_t counter = frame[1] & 0x0Fu;
    if (counter >= kE2eCounterModulo || frame[0] != e2eCrc(data_id, frame, len)) {
      return {E2eStatus::kError, 0};
    }
    if (!synchronised_) {
      synchronised_ = true;
      last_ = counter;
      return {E2eStatus::kOk, 0};
    }
    const auto delta =
        static_cast<std::uint8_t>((counter + kE2eCounterModulo - last_) % kE2eCounterModulo);
    if (delta == 0) return {E2eStatus::kRepeated, 0};
    last_ = counter;  // a wrong sequence resynchronises: the next consecutive frame is OK
    if (delta == 1) return {E2eStatus::kOk, 0};
    if (delta <= max_delta_) return {E2eStatus::kOkSomeLost, static_cast<std::uint8_t>(delta - 1)};
    return {E2eStatus::kWrongSequence, 0};
  }

 private:
  std::uint8_t max_delta_;
  std::uint8_t last_ = 0;
  bool synchronised_ = false;
};

// Sender state: the alive counter of one message.
class E2eSender {
 public:
  constexpr void protect(std::uint16_t data_id, std::uint8_t* frame, std::size_t len) {
    e2eProtect(data_id, counter_, frame, len);
    counter_ = static_cast<std::uint8_t>((counter_ + 1u) % kE2eCounterModulo);
  }

 private:
  std::uint8_t counter_ = 0;
};

}  // namespace vse::can
