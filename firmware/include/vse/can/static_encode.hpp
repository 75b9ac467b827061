// Encoding of a signal whose definition is a compile-time constant (the firmware's own output
// frames, generated from vse.dbc): can::encode's rules (toRaw), with every shift, mask, limit and
// scale folded by the compiler, packed into a payload word that is stored once per frame instead
// of loaded and stored once per signal.
#pragma once

#include <cstdint>

#include "vse/can/codec.hpp"
#include "vse/can/signal.hpp"

namespace vse::can {

// A frame's payload being assembled, as one little-endian word (byte 0 in the low bits).
class PayloadWord {
 public:
  // Packs signal S of message M (an Intel-order signal; the payload starts zeroed, and the DBC
  // guarantees that signals do not overlap). Returns can::encode's EncodeFlag bits.
  template <const MessageDef& M, std::uint8_t S>
  std::uint8_t put(double value) {
    constexpr const SignalDef& s = M.signals[S];
    static_assert(S < M.signal_count, "no such signal");
    static_assert(s.order == ByteOrder::kIntel, "only Intel-order signals are packed in a word");
    constexpr EncodeLimits limits = encodeLimits(s);
    std::int64_t raw = 0;
    const std::uint8_t flags = toRaw(limits, value, raw);
    word_ |= (static_cast<std::uint64_t>(raw) & detail::mask(s.length)) << s.start_bit;
    return flags;
  }

  void store(std::uint8_t* data) const { detail::storeWord(data, word_, true); }

 private:
  std::uint64_t word_ = 0;
};

}  // namespace vse::can
