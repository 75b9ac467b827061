// The Linux SocketCAN backend (NOTES section 7): a raw CAN socket with exact-id receive filters,
// error frames for bus-off/restart, software receive timestamps (converted to CLOCK_MONOTONIC)
// and the kernel's receive-overflow count. An interface that goes down keeps its socket (reads
// and sends fail with ENETDOWN until it is up again); one that is removed (ENODEV) is closed and
// reopened once it exists again. A send the queue refuses (ENOBUFS) is dropped and counted,
// never retried. Receive and send never block; waitForFrame blocks until a frame is pending, for
// the loop that steps on a frame's arrival.
//
// The receive queue asks for kReceiveQueueBytes (Linux's default, 208 KiB, held 278 classic
// frames in user-mode Linux, 0.9 s of the firmware's inputs; 1 MiB held 2,731), so that a loop
// held up for a moment (a busy host, a virtual machine's stall) catches up on every frame
// instead of losing them to the kernel's overflow, which is counted either way. SO_RCVBUFFORCE
// passes net.core.rmem_max where the process has CAP_NET_ADMIN; without it the kernel caps the
// request at rmem_max.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "vse/hal/can_bus.hpp"

namespace vse::hal {

class SocketCanBus {
 public:
  static constexpr std::size_t kMaxFilters = 64;
  static constexpr int kReceiveQueueBytes = 1 << 20;

  SocketCanBus() = default;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  ~SocketCanBus();

  // Opens `interface` and installs exact receive filters for the standard ids given (all
  // frames are received if `ids` is empty). False, with a message, if the socket cannot be
  // created at all (no CAN in the kernel) or the interface does not exist.
  bool open(const std::string& interface, std::span<const std::uint32_t> ids, std::string& error);

  std::size_t receive(std::span<RxFrame> out);
  SendResult send(const CanFrame& f);
  // Blocks until a frame is pending, `deadline_ns` (CLOCK_MONOTONIC) passes or a signal arrives
  // (ppoll). A socket error (the link going down, the interface removed) ends the wait and is
  // taken as receive would take it. While the interface is absent it sleeps until the deadline or
  // the next reopen attempt, whichever comes first.
  bool waitForFrame(std::int64_t deadline_ns);
  BusStatus status() const { return status_; }
  bool endOfInput() const { return false; }
  // The receive queue the kernel granted, bytes (0 before open).
  int receiveQueueBytes() const;

 private:
  bool openSocket(std::string& error);
  void closeSocket();
  void onError(int err);
  void tryReopen();
  void onErrorFrame(std::uint32_t error_class);

  int fd_ = -1;
  std::string interface_;
  std::uint32_t ids_[kMaxFilters] = {};
  std::size_t id_count_ = 0;
  BusStatus status_{};
  std::uint32_t last_overflow_ = 0;
  std::int64_t next_reopen_ns_ = 0;
};

static_assert(WaitableBus<SocketCanBus>);

}  // namespace vse::hal
