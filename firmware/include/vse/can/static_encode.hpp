// Encoding of a signal whose definition is a compile-time constant (the firmware's own output
// frames, generated from vse.dbc): can::encode's rules (toRaw), with every shift, mask, limit and
// scale folded by the compiler, packed into a payload word that is stored once per frame instead
// of loaded and stored once per signal.
//
// On a single-precision FPU (Cortex-M4F), which runs double arithmetic in software at hundreds
// of instructions an operation, a scaled signal is first encoded in float (toRawSingle) and only
// values the float result cannot decide go through toRaw: the bytes are the same on every target.
#pragma once

#include <concepts>
#include <cstdint>

#include "vse/can/codec.hpp"
#include "vse/can/signal.hpp"

namespace vse::can {

#if defined(__ARM_FP) && (__ARM_FP & 0x4) && !(__ARM_FP & 0x8)
inline constexpr bool kSinglePrecisionFpu = true;
#else
inline constexpr bool kSinglePrecisionFpu = false;
#endif

// What toRawSingle needs of a signal, in raw steps.
struct SingleEncodeLimits {
  bool usable;       // offset 0, a positive factor, no SNA value, raw values within +-2^22
  float inv_factor;  // 1 / factor, rounded to float
  float lo, hi;      // just inside the range and the raw limits, in raw steps
};

inline constexpr SingleEncodeLimits singleEncodeLimits(const SignalDef& s) {
  const double raw_lo = static_cast<double>(rawMin(s));
  const double raw_hi = static_cast<double>(rawMax(s));
  const bool usable = s.offset == 0.0 && s.factor > 0.0 && raw_lo >= -4194304.0 &&
                      raw_hi <= 4194304.0 && !s.has_invalid;
  if (!usable) return {false, 0.0f, 0.0f, 0.0f};
  const double lo = s.hasRange() && s.minimum / s.factor > raw_lo ? s.minimum / s.factor : raw_lo;
  const double hi = s.hasRange() && s.maximum / s.factor < raw_hi ? s.maximum / s.factor : raw_hi;
  // Inward by a relative 1e-6 (beyond float's error of the quotient and of these limits
  // themselves), and by 1e-30 so that a limit of 0 excludes 0 and -0.
  const double abs_lo = lo < 0.0 ? -lo : lo;
  const double abs_hi = hi < 0.0 ? -hi : hi;
  return {true, static_cast<float>(1.0 / s.factor), static_cast<float>(lo + 1e-6 * abs_lo + 1e-30),
          static_cast<float>(hi - 1e-6 * abs_hi - 1e-30)};
}

// toRaw's raw value of `value` computed in float, where float is certain to give it: returns
// false, and the caller runs toRaw, for a value near the range's ends, not finite, or near a
// half step. `value` is float(v) for the double v that toRaw is given (v itself in a float
// build). Why it is exact otherwise: with u = 2^-24, q = float(v) * float(1/factor) is the exact
// v / factor within a relative 3u (three roundings; a subnormal float(v) only where q is far
// below a step), and toRaw's double quotient within 2^-53. When q lies more than
// 3e-7 |q| + 1e-6 > 3u |q| from every half step, both round to the same integer, neither is a
// tie, and rounding mode does not matter. When q lies between lo and hi (the range's ends and
// the raw limits, moved inwards by more than those errors), the value is inside the range and
// its raw value inside the raw limits, so toRaw clamps nothing. NaN fails both comparisons.
[[gnu::always_inline]] inline bool toRawSingle(const SingleEncodeLimits& s, float value,
                                               std::int64_t& raw) {
  const float q = value * s.inv_factor;
  if (!(q >= s.lo && q <= s.hi)) return false;
  const std::int32_t nearest = static_cast<std::int32_t>(q >= 0.0f ? q + 0.5f : q - 0.5f);
  const float from_nearest = q - static_cast<float>(nearest);  // exact (Sterbenz), within +-0.5
  const float magnitude = q >= 0.0f ? q : -q;
  const float distance = from_nearest >= 0.0f ? from_nearest : -from_nearest;
  if (distance >= 0.5f - (3e-7f * magnitude + 1e-6f)) return false;
  raw = nearest;
  return true;
}

// A frame's payload being assembled, as one little-endian word (byte 0 in the low bits).
class PayloadWord {
 public:
  // Packs signal S of message M (an Intel-order signal; the payload starts zeroed, and the DBC
  // guarantees that signals do not overlap). Returns can::encode's EncodeFlag bits. A float
  // value (a float build's estimate) is encoded as the double it equals, and reaches
  // toRawSingle without a software conversion.
  template <const MessageDef& M, std::uint8_t S, std::floating_point V>
  std::uint8_t put(V value) {
    constexpr const SignalDef& s = signal<M, S>();
    constexpr EncodeLimits limits = encodeLimits(s);
    constexpr SingleEncodeLimits single = singleEncodeLimits(s);
    std::int64_t raw = 0;
    std::uint8_t flags = kEncodeOk;
    if (!(kSinglePrecisionFpu && single.usable &&
          toRawSingle(single, static_cast<float>(value), raw))) {
      flags = toRaw(limits, static_cast<double>(value), raw);
    }
    pack<M, S>(raw);
    return flags;
  }

  // Packs a whole number into a signal whose raw value is the number itself (factor 1, offset 0:
  // counters, enumerations, bit fields): the raw value and flags of the floating overload, with
  // integer arithmetic only. A single-precision FPU (Cortex-M4F) runs double in software, at
  // hundreds of instructions a signal.
  template <const MessageDef& M, std::uint8_t S, std::integral V>
  requires(sizeof(V) <= 4) std::uint8_t put(V value) {
    constexpr const SignalDef& s = signal<M, S>();
    static_assert(s.factor == 1.0 && s.offset == 0.0, "a scaled signal takes a physical value");
    constexpr std::int64_t lo = static_cast<std::int64_t>(s.minimum);
    constexpr std::int64_t hi = static_cast<std::int64_t>(s.maximum);
    static_assert(!s.hasRange() || (lo == s.minimum && hi == s.maximum),
                  "an integer signal's range is whole numbers");
    constexpr std::int64_t raw_min = rawMin(s);
    constexpr std::int64_t raw_max = rawMax(s);
    std::int64_t raw = value;
    std::uint8_t flags = kEncodeOk;
    if (s.hasRange() && (raw < lo || raw > hi)) {
      flags = kEncodeClamped;
      raw = raw < lo ? lo : hi;
    }
    if (raw < raw_min || raw > raw_max) {
      flags = kEncodeClamped;
      raw = raw < raw_min ? raw_min : raw_max;
    }
    if (s.has_invalid && raw == s.invalid_raw) raw += raw < 0 ? 1 : -1;
    pack<M, S>(raw);
    return flags;
  }

  void store(std::uint8_t* data) const { detail::storeWord(data, word_, true); }

 private:
  template <const MessageDef& M, std::uint8_t S>
  static constexpr const SignalDef& signal() {
    static_assert(S < M.signal_count, "no such signal");
    static_assert(M.signals[S].order == ByteOrder::kIntel,
                  "only Intel-order signals are packed in a word");
    return M.signals[S];
  }

  template <const MessageDef& M, std::uint8_t S>
  void pack(std::int64_t raw) {
    constexpr const SignalDef& s = M.signals[S];
    word_ |= (static_cast<std::uint64_t>(raw) & detail::mask(s.length)) << s.start_bit;
  }

  std::uint64_t word_ = 0;
};

}  // namespace vse::can
