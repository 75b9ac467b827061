// A classic CAN frame as the application sees it, whatever the backend.
#pragma once

#include <cstdint>

namespace vse::hal {

enum CanFrameFlag : std::uint8_t {
  kFrameExtended = 1u << 0,  // 29-bit identifier
  kFrameRemote = 1u << 1,    // remote transmission request
  kFrameError = 1u << 2,     // an error frame from the controller (id holds the error class)
};

struct CanFrame {
  std::uint32_t id = 0;  // without flags
  std::uint8_t len = 0;  // 0..8
  std::uint8_t flags = 0;
  std::uint8_t data[8] = {};

  bool extended() const { return (flags & kFrameExtended) != 0; }
  bool remote() const { return (flags & kFrameRemote) != 0; }
  bool error() const { return (flags & kFrameError) != 0; }
};

// Error classes of an error frame (the id of a kFrameError frame), as SocketCAN's
// linux/can/error.h numbers them, so that every backend reports the same thing.
enum CanErrorClass : std::uint32_t {
  kErrorTxTimeout = 0x001,
  kErrorLostArbitration = 0x002,
  kErrorController = 0x004,
  kErrorProtocol = 0x008,
  kErrorTransceiver = 0x010,
  kErrorNoAck = 0x020,
  kErrorBusOff = 0x040,
  kErrorBusError = 0x080,
  kErrorRestarted = 0x100,
};

struct RxFrame {
  CanFrame frame;
  // Receive time on the bus's monotonic clock (the loop's): never later than the clock's now
  // when the frame is received, which the loop's freshness and flood rules rely on.
  std::int64_t timestamp_ns = 0;
};

}  // namespace vse::hal
