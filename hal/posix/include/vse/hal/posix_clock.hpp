// The Linux clock: CLOCK_MONOTONIC, and clock_nanosleep to an absolute deadline (which returns
// at once when the deadline has passed, and returns the error code rather than setting errno).
#pragma once

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <ctime>

#include "vse/hal/can_bus.hpp"

namespace vse::hal {

class PosixClock {
 public:
  std::int64_t now() const {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
  }
  void sleepUntil(std::int64_t t) const {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      if (interrupted_ != nullptr && *interrupted_) return;
    }
  }
  // A flag (set by a signal handler) that ends a sleep early.
  void setInterruptFlag(const volatile std::sig_atomic_t* flag) { interrupted_ = flag; }

 private:
  const volatile std::sig_atomic_t* interrupted_ = nullptr;
};

static_assert(Clock<PosixClock>);

}  // namespace vse::hal
