// Bare-metal CAN: what an integrator implements for their chip's CAN controller, and the
// adapter that turns it into the firmware's CanBus. The controller's driver (registers, mailbox
// or FIFO, interrupt) stays the integrator's; the loop polls it, so it needs no RTOS and no heap,
// unless the driver can also sleep until a frame arrives (waitForFrame, below). See
// docs/targets.md, "Bringing up a new board".
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

#include "vse/hal/can_bus.hpp"

namespace vse::hal {

template <typename C>
concept CanController = requires(C c, const C cc, CanFrame& f, std::int64_t& t,
                                 const CanFrame& out) {
  // Takes the oldest received frame (from the controller's FIFO or the driver's ISR ring) and
  // its receive time in ns on the loop's clock (no later than now); false when none is pending.
  // Never blocks.
  { c.read(f, t) } -> std::same_as<bool>;
  // Queues a frame for transmission; false when the transmit mailboxes are full.
  { c.write(out) } -> std::same_as<bool>;
  // The controller's state and error counters (bus-off, error-passive, overruns).
  { cc.status() } -> std::same_as<BusStatus>;
};

// Optional: a driver that can sleep until its receive interrupt or an absolute deadline on the
// loop's clock (WFI with a timer compare, an RTOS event with a timeout), so that the IMU-stepped
// loop waits on it instead of polling. True when a frame is pending.
template <typename C>
concept WaitingController = CanController<C> && requires(C c, std::int64_t deadline_ns) {
  { c.waitForFrame(deadline_ns) } -> std::same_as<bool>;
};

// The firmware's CanBus over a polled controller.
template <CanController Controller>
class ControllerBus {
 public:
  explicit ControllerBus(Controller& c) : controller_(c) {}

  std::size_t receive(std::span<RxFrame> out) {
    std::size_t n = 0;
    while (n < out.size() && controller_.read(out[n].frame, out[n].timestamp_ns)) ++n;
    return n;
  }
  SendResult send(const CanFrame& f) {
    if (controller_.write(f)) return SendResult::kSent;
    ++tx_dropped_;
    return SendResult::kDropped;
  }
  BusStatus status() const {
    BusStatus s = controller_.status();
    s.tx_dropped += tx_dropped_;
    return s;
  }
  // Only where the driver can wait (WaitingController): the bus is then a WaitableBus.
  bool waitForFrame(std::int64_t deadline_ns) requires WaitingController<Controller> {
    return controller_.waitForFrame(deadline_ns);
  }
  // A controller on a live bus never ends; a recorded one (the demonstration) does.
  bool endOfInput() const {
    if constexpr (requires { controller_.exhausted(); }) {
      return controller_.exhausted();
    } else {
      return false;
    }
  }

 private:
  Controller& controller_;
  std::uint32_t tx_dropped_ = 0;
};

}  // namespace vse::hal
