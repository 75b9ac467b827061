#include "vse/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace vse::hal {
namespace {

std::int64_t clockNs(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

timespec toTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

constexpr std::int64_t kReopenIntervalNs = 100'000'000;  // retry a removed interface at 10 Hz

}  // namespace

SocketCanBus::~SocketCanBus() {
  closeSocket();
}

bool SocketCanBus::open(const std::string& interface, std::span<const std::uint32_t> ids,
                        std::string& error) {
  if (ids.size() > kMaxFilters) {
    error = "too many receive ids";
    return false;
  }
  interface_ = interface;
  id_count_ = ids.size();
  for (std::size_t i = 0; i < ids.size(); ++i) ids_[i] = ids[i];
  return openSocket(error);
}

bool SocketCanBus::openSocket(std::string& error) {
  closeSocket();
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error = std::string("socket(PF_CAN): ") + std::strerror(errno) +
            (errno == EAFNOSUPPORT ? " (this kernel has no CAN support)" : "");
    return false;
  }
  // Exact-id filters: the mask must include the EFF and RTR flags, or extended and remote
  // frames with the same low bits would pass too (NOTES section 7).
  can_filter filters[kMaxFilters];
  for (std::size_t i = 0; i < id_count_; ++i) {
    filters[i].can_id = ids_[i] & CAN_SFF_MASK;
    filters[i].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK;
  }
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                  CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                  CAN_ERR_RESTARTED;
  const int one = 1;
  bool ok = true;
  if (id_count_ > 0) {
    ok = ok && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                          static_cast<socklen_t>(id_count_ * sizeof(can_filter))) == 0;
  }
  ok = ok && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) == 0;
  ok = ok && setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one) == 0;
  ok = ok && setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) == 0;
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &kReceiveQueueBytes, sizeof(int)) != 0) {
    // Best effort: the default queue still works, and receiveQueueBytes() says what it is.
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &kReceiveQueueBytes, sizeof(int));
  }
  if (!ok) {
    error = std::string("setsockopt: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  const unsigned index = if_nametoindex(interface_.c_str());
  if (index == 0) {
    error = interface_ + ": no such interface";
    ::close(fd);
    status_.state = BusState::kAbsent;
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = interface_ + ": bind: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  const bool up = ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) != 0;
  status_.state = up ? BusState::kUp : BusState::kDown;
  last_overflow_ = 0;
  return true;
}

int SocketCanBus::receiveQueueBytes() const {
  int bytes = 0;
  socklen_t length = sizeof bytes;
  if (fd_ < 0 || getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, &length) != 0) return 0;
  return bytes;
}

void SocketCanBus::closeSocket() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SocketCanBus::onError(int err) {
  if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) return;
  if (err == ENETDOWN) {
    status_.state = BusState::kDown;  // keep the socket; it works again once the link is up
    return;
  }
  ++status_.bus_errors;
  if (err == ENODEV || err == ENXIO) {
    // The interface was removed: the socket is unbound for good. Reopen when it is back.
    closeSocket();
    status_.state = BusState::kAbsent;
    next_reopen_ns_ = 0;
  }
}

void SocketCanBus::tryReopen() {
  const std::int64_t now = clockNs(CLOCK_MONOTONIC);
  if (now < next_reopen_ns_) return;
  next_reopen_ns_ = now + kReopenIntervalNs;
  std::string ignored;
  if (openSocket(ignored)) ++status_.reopens;
}

void SocketCanBus::onErrorFrame(std::uint32_t error_class) {
  ++status_.bus_errors;
  if ((error_class & CAN_ERR_BUSOFF) != 0) {
    status_.state = BusState::kBusOff;
  } else if ((error_class & CAN_ERR_RESTARTED) != 0) {
    status_.state = BusState::kUp;
  } else if ((error_class & CAN_ERR_CRTL) != 0 && status_.state == BusState::kUp) {
    status_.state = BusState::kErrorPassive;
  }
}

std::size_t SocketCanBus::receive(std::span<RxFrame> out) {
  if (fd_ < 0) {
    tryReopen();
    if (fd_ < 0) return 0;
  }
  // Receive timestamps are CLOCK_REALTIME; move them onto the monotonic clock. A frame cannot
  // have come after it is read: a stamp the mapping puts later (the realtime clock stepped back
  // while the frame was queued, as NTP or a user may step it) is the read time instead. Left in
  // the future, it kept its message fresh for as long as the step (vcan_clock_step).
  const std::int64_t realtime_to_monotonic = clockNs(CLOCK_MONOTONIC) - clockNs(CLOCK_REALTIME);
  std::size_t n = 0;
  while (n < out.size()) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (got < 0) {
      onError(errno);
      break;
    }
    if (static_cast<std::size_t>(got) != CAN_MTU) continue;  // not a classic frame
    if (status_.state == BusState::kDown || status_.state == BusState::kAbsent) {
      status_.state = BusState::kUp;
    }
    RxFrame& r = out[n];
    const std::int64_t read_ns = clockNs(CLOCK_MONOTONIC);
    r.timestamp_ns = read_ns;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        const std::int64_t stamp = std::int64_t{tv.tv_sec} * 1'000'000'000 +
                                   std::int64_t{tv.tv_usec} * 1000 + realtime_to_monotonic;
        r.timestamp_ns = stamp < read_ns ? stamp : read_ns;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        status_.rx_overflow += dropped - last_overflow_;  // the kernel's count is cumulative
        last_overflow_ = dropped;
      }
    }
    CanFrame& f = r.frame;
    f = CanFrame{};
    if ((cf.can_id & CAN_ERR_FLAG) != 0) {
      f.flags = kFrameError;
      f.id = cf.can_id & CAN_ERR_MASK;
      onErrorFrame(f.id);
    } else {
      f.flags = static_cast<std::uint8_t>(((cf.can_id & CAN_EFF_FLAG) != 0 ? kFrameExtended : 0) |
                                          ((cf.can_id & CAN_RTR_FLAG) != 0 ? kFrameRemote : 0));
      f.id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) != 0 ? CAN_EFF_MASK : CAN_SFF_MASK);
    }
    f.len = cf.len > 8 ? 8 : cf.len;
    std::memcpy(f.data, cf.data, 8);
    ++n;
  }
  return n;
}

bool SocketCanBus::waitForFrame(std::int64_t deadline_ns) {
  if (fd_ < 0) {
    // Nothing to wait on until receive() reopens the interface.
    const timespec until =
        toTimespec(deadline_ns < next_reopen_ns_ ? deadline_ns : next_reopen_ns_);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr);  // a signal ends it early
    return false;
  }
  const std::int64_t wait_ns = deadline_ns - clockNs(CLOCK_MONOTONIC);
  pollfd p{fd_, POLLIN, 0};
  const timespec timeout = toTimespec(wait_ns > 0 ? wait_ns : 0);
  if (::ppoll(&p, 1, &timeout, nullptr) <= 0) return false;  // the deadline, or a signal (EINTR)
  if ((p.revents & POLLERR) != 0 && (p.revents & POLLIN) == 0) {
    // Taking the error clears it; left pending, it would end every wait at once.
    int err = 0;
    socklen_t length = sizeof err;
    if (getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &length) == 0 && err != 0) onError(err);
    return false;
  }
  return (p.revents & POLLIN) != 0;
}

SendResult SocketCanBus::send(const CanFrame& f) {
  if (fd_ < 0) {
    ++status_.tx_dropped;
    return SendResult::kDropped;
  }
  can_frame cf{};
  cf.can_id = f.id | (f.extended() ? CAN_EFF_FLAG : 0u) | (f.remote() ? CAN_RTR_FLAG : 0u);
  cf.len = f.len > 8 ? 8 : f.len;
  std::memcpy(cf.data, f.data, 8);
  const ssize_t wrote = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
  if (wrote == static_cast<ssize_t>(sizeof cf)) {
    if (status_.state == BusState::kDown || status_.state == BusState::kAbsent) {
      status_.state = BusState::kUp;
    }
    return SendResult::kSent;
  }
  // ENOBUFS (queue full), EAGAIN, ENETDOWN: dropped and counted, never retried in the loop.
  ++status_.tx_dropped;
  if (wrote < 0) onError(errno);
  return SendResult::kDropped;
}

}  // namespace vse::hal
