// ControllerBus, the firmware's bus over a bare-metal CAN controller's driver: frames in order,
// refused sends counted on top of the controller's own counters, the end of a recorded input, and
// the wait a driver may offer, which makes the IMU-stepped loop sleep until a frame arrives.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware_test_support.hpp"
#include "vse/hal/can_controller.hpp"

namespace {

using vse::hal::CanFrame;
using vse::hal::ControllerBus;
using vse::hal::ManualClock;
using vse::hal::RxFrame;
using vse::test::kMs;

// A driver whose receive FIFO holds the frames injected, each readable once the clock has reached
// its time, and which takes the first `mailboxes` frames written (then its mailboxes stay full).
struct PolledController {
  ManualClock& clock;
  std::vector<RxFrame> fifo = {};
  std::size_t next = 0;
  std::size_t mailboxes = 3;
  std::vector<CanFrame> written = {};
  std::vector<std::int64_t> written_at = {};
  vse::hal::BusStatus controller_status = {};

  void inject(const CanFrame& f, std::int64_t t) { fifo.push_back({f, t}); }
  bool read(CanFrame& f, std::int64_t& t) {
    if (next >= fifo.size() || fifo[next].timestamp_ns > clock.now()) return false;
    f = fifo[next].frame;
    t = fifo[next++].timestamp_ns;
    return true;
  }
  bool write(const CanFrame& f) {
    if (written.size() >= mailboxes) return false;
    written.push_back(f);
    written_at.push_back(clock.now());
    return true;
  }
  vse::hal::BusStatus status() const { return controller_status; }
};

// The same driver, able to sleep until its next frame or the deadline (a WFI, here the clock
// running on); it counts its waits.
struct WaitingController : PolledController {
  std::size_t waits = 0;
  bool exhausted() const { return next >= fifo.size(); }
  bool waitForFrame(std::int64_t deadline) {
    ++waits;
    const bool pending = next < fifo.size() && fifo[next].timestamp_ns <= deadline;
    clock.sleepUntil(pending ? fifo[next].timestamp_ns : deadline);
    return pending;
  }
};

static_assert(vse::hal::CanBus<ControllerBus<PolledController>>);
static_assert(!vse::hal::WaitableBus<ControllerBus<PolledController>>);
static_assert(vse::hal::WaitableBus<ControllerBus<WaitingController>>);

CanFrame frameWithId(std::uint32_t id) {
  CanFrame f;
  f.id = id;
  f.len = 8;
  return f;
}

TEST(ControllerBus, DeliversTheFramesDueInOrderInBatches) {
  ManualClock clock{100 * kMs};
  PolledController controller{clock};
  for (std::uint32_t i = 0; i < 5; ++i) controller.inject(frameWithId(0x100 + i), 90 * kMs + i);
  controller.inject(frameWithId(0x1FF), 200 * kMs);  // not due yet
  ControllerBus<PolledController> bus(controller);
  RxFrame out[3];
  ASSERT_EQ(bus.receive(out), 3u);
  ASSERT_EQ(bus.receive(out), 2u);
  EXPECT_EQ(out[0].frame.id, 0x103u);
  EXPECT_EQ(out[1].frame.id, 0x104u);
  EXPECT_EQ(out[1].timestamp_ns, 90 * kMs + 4);
  EXPECT_EQ(bus.receive(out), 0u);
  EXPECT_FALSE(bus.endOfInput());  // a live controller's input never ends
}

TEST(ControllerBus, CountsRefusedSendsOnTopOfTheControllersCounters) {
  ManualClock clock;
  PolledController controller{clock};
  controller.controller_status.state = vse::hal::BusState::kErrorPassive;
  controller.controller_status.tx_dropped = 2;
  controller.controller_status.rx_overflow = 7;
  ControllerBus<PolledController> bus(controller);
  int sent = 0;
  for (int i = 0; i < 5; ++i) sent += bus.send(frameWithId(0x200)) == vse::hal::SendResult::kSent;
  EXPECT_EQ(sent, 3);
  const vse::hal::BusStatus s = bus.status();
  EXPECT_EQ(s.tx_dropped, 2u + 2u);
  EXPECT_EQ(s.rx_overflow, 7u);
  EXPECT_EQ(s.state, vse::hal::BusState::kErrorPassive);
}

// The IMU-or-timeout loop on a driver that can wait: it sleeps until each frame, so each step is
// sent at its IMU frame's time; with the IMU silent it wakes at the deadlines and steps without it.
TEST(ControllerBus, TheImuSteppedLoopWaitsOnADriverThatCanWait) {
  ManualClock clock{995 * kMs};
  WaitingController controller{{clock}, 0};
  controller.mailboxes = 1'000'000;
  vse::test::SteadyTurn car;
  for (int k = 0; k < 100; ++k) car.send(controller, 1'000 * kMs + k * 10 * kMs, true, k < 80);
  ControllerBus<WaitingController> bus(controller);
  vse::app::LoopConfig config;
  config.trigger = vse::app::StepTrigger::kImuFrameOrTimeout;
  vse::app::FirmwareLoop<ControllerBus<WaitingController>, ManualClock,
                         vse::estimator::MlpRaekf<double>>
      loop(bus, clock, config, vse::estimator::defaultConfig(), vse::test::kMlpRaekf);
  loop.run([] { return false; });
  EXPECT_TRUE(bus.endOfInput());
  // 80 steps on the IMU; then one 15 ms after the last IMU frame and one every 10 ms, 19 before the
  // last speed frame (1,990.3 ms) ends the input.
  EXPECT_EQ(loop.counters().steps, 99u);
  EXPECT_EQ(loop.counters().timeout_steps, 19u);
  // One wait until each of the 280 frames' times, and one to each deadline.
  EXPECT_EQ(controller.waits, 280u + 19u);
  std::vector<std::int64_t> step_times;  // when each step's VSE_VELOCITY went out
  for (std::size_t i = 0; i < controller.written.size(); ++i) {
    if (controller.written[i].id == vse::protocol::kVseVelocity.id)
      step_times.push_back(controller.written_at[i]);
  }
  ASSERT_EQ(step_times.size(), 99u);
  const std::int64_t first_imu = 1'000 * kMs + 600'000;
  for (std::int64_t k = 0; k < 80; ++k) EXPECT_EQ(step_times[k], first_imu + k * 10 * kMs) << k;
  for (std::int64_t j = 0; j < 19; ++j)
    EXPECT_EQ(step_times[80 + j], first_imu + 79 * 10 * kMs + 15 * kMs + j * 10 * kMs) << j;
}

}  // namespace
