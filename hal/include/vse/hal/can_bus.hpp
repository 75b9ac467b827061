// The interfaces the firmware application is written against: a CAN bus and a clock. They are
// concepts, not virtual classes, so the loop is compiled against its backend and nothing is
// dispatched at run time. Backends: hal/socketcan (Linux), hal/replay (candump logs),
// hal/memory (tests and benchmarks).
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

#include "vse/hal/can_frame.hpp"

namespace vse::hal {

enum class BusState : std::uint8_t {
  kUp,
  kErrorPassive,  // the controller reported error-passive or warning
  kBusOff,        // the controller is off the bus until restarted
  kDown,          // the interface is down (the socket is kept; it comes back when it is up)
  kAbsent,        // the interface does not exist (the backend reopens when it appears)
};

struct BusStatus {
  BusState state = BusState::kUp;
  std::uint32_t rx_overflow = 0;  // frames the receive queue dropped (kernel count)
  std::uint32_t tx_dropped = 0;   // sends dropped: queue full (ENOBUFS) or interface not up
  std::uint32_t bus_errors = 0;   // error frames and receive/send errors seen
  std::uint32_t reopens = 0;      // times the backend reopened the interface
};

enum class SendResult : std::uint8_t {
  kSent,
  kDropped,  // not sent and not retried; counted in BusStatus::tx_dropped
};

template <typename B>
concept CanBus = requires(B bus, const B cbus, std::span<RxFrame> out, const CanFrame& f) {
  // Non-blocking: moves every pending frame that fits into `out`, returns how many.
  { bus.receive(out) } -> std::same_as<std::size_t>;
  { bus.send(f) } -> std::same_as<SendResult>;
  { cbus.status() } -> std::same_as<BusStatus>;
  // True once a finite source (a replayed log) has delivered everything.
  { cbus.endOfInput() } -> std::same_as<bool>;
};

// Optional: a bus that can block until a frame is pending, so that a loop stepping on a frame
// wakes when it arrives rather than at its next poll. `deadline` is absolute, ns, on the clock the
// bus stamps frames with (the loop's clock); the wait also ends early on a signal or an error. True
// when something is pending to receive.
template <typename B>
concept WaitableBus = CanBus<B> && requires(B bus, std::int64_t deadline) {
  { bus.waitForFrame(deadline) } -> std::same_as<bool>;
};

template <typename C>
concept Clock = requires(C clock, std::int64_t t) {
  { clock.now() } -> std::same_as<std::int64_t>;  // monotonic, ns
  clock.sleepUntil(t);                            // absolute deadline, ns
};

}  // namespace vse::hal
