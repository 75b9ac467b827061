// An in-memory CAN bus with fixed-capacity queues in both directions, for tests and benchmarks:
// the test injects frames as the car would send them and reads back what the firmware sent.
// No heap: the capacity is a template argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "vse/hal/can_bus.hpp"

namespace vse::hal {

template <std::size_t Capacity>
class FrameQueue {
 public:
  bool push(const RxFrame& f) {
    if (size_ == Capacity) return false;
    items_[(head_ + size_) % Capacity] = f;
    ++size_;
    return true;
  }
  bool pop(RxFrame& f) {
    if (size_ == 0) return false;
    f = items_[head_];
    head_ = (head_ + 1) % Capacity;
    --size_;
    return true;
  }
  std::size_t size() const { return size_; }
  void clear() { head_ = size_ = 0; }

 private:
  std::array<RxFrame, Capacity> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

template <std::size_t Capacity = 64>
class MemoryBus {
 public:
  // Test side.
  bool inject(const CanFrame& f, std::int64_t timestamp_ns) {
    if (rx_.push({f, timestamp_ns})) return true;
    ++status_.rx_overflow;
    return false;
  }
  bool takeSent(CanFrame& f) {
    RxFrame r;
    if (!tx_.pop(r)) return false;
    f = r.frame;
    return true;
  }
  std::size_t sentCount() const { return tx_.size(); }
  void clearSent() { tx_.clear(); }
  void setState(BusState s) { status_.state = s; }
  void setSendTime(std::int64_t t) { send_time_ = t; }

  // Firmware side (CanBus).
  std::size_t receive(std::span<RxFrame> out) {
    std::size_t n = 0;
    while (n < out.size() && rx_.pop(out[n])) ++n;
    return n;
  }
  SendResult send(const CanFrame& f) {
    if (status_.state != BusState::kUp || !tx_.push({f, send_time_})) {
      ++status_.tx_dropped;
      return SendResult::kDropped;
    }
    return SendResult::kSent;
  }
  BusStatus status() const { return status_; }
  bool endOfInput() const { return false; }

 private:
  FrameQueue<Capacity> rx_;
  FrameQueue<Capacity> tx_;
  BusStatus status_{};
  std::int64_t send_time_ = 0;
};

// A clock that only moves when told: sleepUntil jumps to the deadline (never backwards).
class ManualClock {
 public:
  explicit ManualClock(std::int64_t start_ns = 0) : now_(start_ns) {}
  std::int64_t now() const { return now_; }
  void sleepUntil(std::int64_t t) {
    if (t > now_) now_ = t;
  }
  void advance(std::int64_t dt) { now_ += dt; }

 private:
  std::int64_t now_;
};

static_assert(CanBus<MemoryBus<>>);
static_assert(Clock<ManualClock>);

}  // namespace vse::hal
