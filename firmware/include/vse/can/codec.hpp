// The generic, heap-free signal codec: packs and unpacks any signal a SignalDef describes
// (Intel or Motorola, signed or unsigned, 1..64 bits, factor/offset) in a classic 8-byte frame.
// Raw bits are moved with one 64-bit load, shift and store, not bit by bit.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "vse/can/signal.hpp"

namespace vse::can {

inline constexpr std::size_t kClassicPayload = 8;

namespace detail {

inline constexpr std::uint64_t byteswap64(std::uint64_t v) {
#if defined(__GNUC__)
  return __builtin_bswap64(v);
#else
  std::uint64_t r = 0;
  for (int i = 0; i < 8; ++i, v >>= 8) r = (r << 8) | (v & 0xFFu);
  return r;
#endif
}

inline constexpr std::uint64_t mask(std::uint8_t length) {
  return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1u;
}

// The payload as one 64-bit word, in little-endian (Intel) or big-endian (Motorola) byte order:
// one load (and a byte swap for the other order) on any host, instead of a loop over bytes.
inline std::uint64_t loadWord(const std::uint8_t* d, bool little) {
  std::uint64_t v;
  std::memcpy(&v, d, 8);
  if ((std::endian::native == std::endian::little) != little) v = byteswap64(v);
  return v;
}

inline void storeWord(std::uint8_t* d, std::uint64_t v, bool little) {
  if ((std::endian::native == std::endian::little) != little) v = byteswap64(v);
  std::memcpy(d, &v, 8);
}

// Position of the signal's LSB counted from the LSB of the 64-bit word the order loads.
inline constexpr unsigned lsbShift(const SignalDef& s) {
  if (s.order == ByteOrder::kIntel) return s.start_bit;
  // Motorola: the start bit is the MSB in sawtooth numbering; in big-endian linear numbering
  // (bit 0 = MSB of byte 0) it is byte*8 + (7 - bit), and the LSB lies length-1 bits after it.
  const unsigned msb_linear = (s.start_bit / 8u) * 8u + (7u - s.start_bit % 8u);
  return 63u - (msb_linear + s.length - 1u);
}

}  // namespace detail

// Raw bits of a signal (unsigned, not sign-extended).
inline std::uint64_t extractRaw(const std::uint8_t* data, const SignalDef& s) {
  const std::uint64_t word = detail::loadWord(data, s.order == ByteOrder::kIntel);
  return (word >> detail::lsbShift(s)) & detail::mask(s.length);
}

inline void insertRaw(std::uint8_t* data, const SignalDef& s, std::uint64_t raw) {
  const bool little = s.order == ByteOrder::kIntel;
  const unsigned shift = detail::lsbShift(s);
  const std::uint64_t m = detail::mask(s.length) << shift;
  detail::storeWord(data, (detail::loadWord(data, little) & ~m) | ((raw << shift) & m), little);
}

// The raw value as an integer, sign-extended for signed signals.
inline constexpr std::int64_t rawToInteger(const SignalDef& s, std::uint64_t raw) {
  if (!s.is_signed || s.length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (s.length - 1u);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

inline constexpr std::int64_t rawMin(const SignalDef& s) {
  if (!s.is_signed) return 0;
  return s.length >= 64 ? std::numeric_limits<std::int64_t>::min()
                        : -(std::int64_t{1} << (s.length - 1u));
}

inline constexpr std::int64_t rawMax(const SignalDef& s) {
  if (s.length >= 64) return std::numeric_limits<std::int64_t>::max();
  return s.is_signed ? (std::int64_t{1} << (s.length - 1u)) - 1
                     : static_cast<std::int64_t>(detail::mask(s.length));
}

enum class DecodeStatus : std::uint8_t {
  kOk,
  kNotAvailable,  // the raw value the DBC names "SNA": the sender has no valid value
  kOutOfRange,    // physical value outside the DBC's [minimum, maximum]
};

template <typename Value>
struct DecodedAs {
  Value value;  // physical, in the DBC's unit (NaN when not available)
  DecodeStatus status;
};
using Decoded = DecodedAs<double>;
using DecodedSingle = DecodedAs<float>;

inline Decoded decode(const std::uint8_t* data, const SignalDef& s) {
  const std::int64_t raw = rawToInteger(s, extractRaw(data, s));
  if (s.has_invalid && raw == s.invalid_raw) {
    return {std::numeric_limits<double>::quiet_NaN(), DecodeStatus::kNotAvailable};
  }
  const double value = static_cast<double>(raw) * s.factor + s.offset;
  // A millionth of a raw step of slack: raw * factor lands a rounding error beyond a limit
  // that is itself on the raw grid (1023 * 2e-5 > 0.02046 in binary floating point).
  const double slack = 1e-6 * std::fabs(s.factor);
  if (s.hasRange() && (value < s.minimum - slack || value > s.maximum + slack)) {
    return {value, DecodeStatus::kOutOfRange};
  }
  return {value, DecodeStatus::kOk};
}

// decode() in float arithmetic, for a build whose filter runs in float: a single-precision FPU
// (Cortex-M4F) runs double in software, at hundreds of instructions an operation. The verdict is
// always decode()'s; the value is raw x factor + offset in float, within
// 2^-21 (|raw x factor| + |offset|) of decode()'s. Why the verdict is the same: with u = 2^-24, the
// float value lies within 4.1u |raw x factor| + 2u |offset| of the exact one and each float limit
// within u of the DBC's, so a float value more than 16u (|raw x factor| + |offset| + |minimum| +
// |maximum|) inside both limits is inside decode()'s range too; anything nearer a limit, or beyond
// it, goes through decode().
inline DecodedSingle decodeSingle(const std::uint8_t* data, const SignalDef& s) {
  const std::int64_t raw = rawToInteger(s, extractRaw(data, s));
  if (s.has_invalid && raw == s.invalid_raw) {
    return {std::numeric_limits<float>::quiet_NaN(), DecodeStatus::kNotAvailable};
  }
  // A raw value that fits 32 bits converts in the FPU; a wider one in software, rounded.
  const float raw_f = raw >= INT32_MIN && raw <= INT32_MAX
                          ? static_cast<float>(static_cast<std::int32_t>(raw))
                          : static_cast<float>(raw);
  const float scaled = raw_f * static_cast<float>(s.factor);
  const float offset = static_cast<float>(s.offset);
  const float value = scaled + offset;
  if (s.hasRange()) {
    const float lo = static_cast<float>(s.minimum);
    const float hi = static_cast<float>(s.maximum);
    const float margin =
        0x1p-20f * (std::fabs(scaled) + std::fabs(offset) + std::fabs(lo) + std::fabs(hi));
    if (!(value > lo + margin && value < hi - margin)) {
      const Decoded d = decode(data, s);
      return {static_cast<float>(d.value), d.status};
    }
  }
  return {value, DecodeStatus::kOk};
}

// Flags of encode(): what happened to a value that did not fit.
enum EncodeFlag : std::uint8_t {
  kEncodeOk = 0,
  kEncodeClamped = 1u << 0,    // outside the range: the nearest end was sent, never a wrap
  kEncodeNotFinite = 1u << 1,  // NaN/Inf: the SNA value was sent (or 0 if the signal has none)
};

// What encoding needs of a signal, as plain values: a constexpr EncodeLimits (static_encode.hpp)
// makes every one of them a constant in the inlined toRaw.
struct EncodeLimits {
  double factor, offset, minimum, maximum;
  bool has_range;
  double raw_min, raw_max;  // as doubles, for the comparison with the rounded value
  std::int64_t raw_min_int, raw_max_int;
  bool has_invalid;
  std::int64_t invalid_raw;
};

inline constexpr EncodeLimits encodeLimits(const SignalDef& s) {
  return {s.factor,
          s.offset,
          s.minimum,
          s.maximum,
          s.hasRange(),
          static_cast<double>(rawMin(s)),
          static_cast<double>(rawMax(s)),
          rawMin(s),
          rawMax(s),
          s.has_invalid,
          s.invalid_raw};
}

// The raw value a physical value (DBC unit) goes out as: rounded to the nearest raw step,
// clamped to the range, never the SNA pattern unless the value is not finite. Returns the
// EncodeFlag bits.
[[gnu::always_inline]] inline std::uint8_t toRaw(const EncodeLimits& s, double value,
                                                 std::int64_t& raw) {
  if (!std::isfinite(value)) {
    raw = s.has_invalid ? s.invalid_raw : 0;
    return kEncodeNotFinite;
  }
  std::uint8_t flags = kEncodeOk;
  if (s.has_range && (value < s.minimum || value > s.maximum)) {
    flags = kEncodeClamped;
    value = value < s.minimum ? s.minimum : s.maximum;
  }
  const double r = std::nearbyint((value - s.offset) / s.factor);
  if (r < s.raw_min || r > s.raw_max) flags = kEncodeClamped;
  raw = r < s.raw_min ? s.raw_min_int
                      : (r > s.raw_max ? s.raw_max_int : static_cast<std::int64_t>(r));
  // A valid value never goes out as the SNA pattern.
  if (s.has_invalid && raw == s.invalid_raw) raw += raw < 0 ? 1 : -1;
  return flags;
}

// Writes the physical value (DBC unit) into the frame, rounded to the nearest raw step.
inline std::uint8_t encode(std::uint8_t* data, const SignalDef& s, double value) {
  std::int64_t raw = 0;
  const std::uint8_t flags = toRaw(encodeLimits(s), value, raw);
  insertRaw(data, s, static_cast<std::uint64_t>(raw) & detail::mask(s.length));
  return flags;
}

}  // namespace vse::can
