#!/usr/bin/env python3
"""A third-party client of vse-firmware on a SocketCAN interface, in python3-can, with the DBC
codec of tools/dbc/dbccodec.py (independent of the firmware's C++ codec).

  vse_client.py frame MESSAGE [--counter N] [--set SIGNAL=VALUE] [--raw SIGNAL=RAW]
                [--bad-crc] [--dlc N]       print an id#data string for cansend
  vse_client.py feed [--duration S] [--imu-gap START END] [--speed M/S] [--yaw-rate RAD/S]
                [--no-speed]                  send steering, IMU and speed frames at 100 Hz
  vse_client.py client [--duration S]         send a steady turn, read the estimates back and
                                              check them (exit 1 if a check fails)
"""
import argparse
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "dbc"))
import dbccodec  # noqa: E402

DBC = os.path.join(ROOT, "firmware", "protocol", "vse.dbc")
BY_NAME, BY_ID = dbccodec.load(DBC)
STEERING_RATIO = 16.0  # the paper's car, the firmware's default vehicle


def payload(name, values, counter, raw=None):
    msg = BY_NAME[name]
    return dbccodec.protect(msg, dbccodec.encode(msg, values, raw), counter)


class Sensors:
    """The car's three sensor messages for a steady turn, with their alive counters."""

    def __init__(self, speed, yaw_rate):
        self.speed, self.yaw_rate = speed, yaw_rate
        self.counters = {"VSE_STEERING": 0, "VSE_IMU": 0, "VSE_SPEED": 0}

    def frames(self, with_imu=True, with_speed=True):
        wheelbase = 2.57  # lf + lr of the paper's car, m: a kinematic steering guess
        delta = math.atan(self.yaw_rate * wheelbase / max(self.speed, 1.0))
        values = {
            "VSE_STEERING": {"SteeringWheelAngle": math.degrees(delta) * STEERING_RATIO},
            "VSE_SPEED": {"VehicleSpeed": self.speed * 3.6},
            "VSE_IMU": {"YawRate": math.degrees(self.yaw_rate),
                        "LateralAccel": self.speed * self.yaw_rate, "LongitudinalAccel": 0.0},
        }
        out = []
        for name in ("VSE_STEERING", "VSE_SPEED", "VSE_IMU"):
            if (name == "VSE_IMU" and not with_imu) or (name == "VSE_SPEED" and not with_speed):
                continue
            out.append((BY_NAME[name].id, payload(name, values[name], self.counters[name])))
            self.counters[name] = (self.counters[name] + 1) % 15
        return out


def open_bus(interface):
    import can  # python3-can
    import socket
    bus = can.Bus(interface="socketcan", channel=interface)
    # A receive queue of 1 MiB (the default holds a few hundred frames): user-mode Linux on a slow
    # host once ran this client late enough for the queue to overflow, and a frame the client
    # never read showed up as a gap in an alive counter. SO_RCVBUFFORCE (root, as in user-mode
    # Linux here) passes net.core.rmem_max, which caps SO_RCVBUF at 208 KiB; Python's socket
    # module does not name it (33 in Linux's asm-generic/socket.h).
    try:
        bus.socket.setsockopt(socket.SOL_SOCKET, getattr(socket, "SO_RCVBUFFORCE", 33), 1 << 20)
    except OSError:
        bus.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    return bus


def send_all(bus, frames):
    import can
    for fid, data in frames:
        try:
            bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
        except can.CanError:
            return False  # interface down or removed: the caller carries on
    return True


def cmd_frame(args):
    msg = BY_NAME[args.message]
    values = dict((k, float(v)) for k, v in (s.split("=") for s in args.set))
    raw = dict((k, int(v, 0)) for k, v in (s.split("=") for s in args.raw))
    data = payload(args.message, values, args.counter, raw)
    if args.bad_crc:
        data[0] ^= 0x5A
    data = data[:args.dlc] if args.dlc is not None else data
    print(f"{msg.id:03X}#{bytes(data).hex().upper()}")
    return 0


PERIOD = 0.01  # s, the sensors' and the firmware's period


def next_period(start):
    """The start of the next period on the wall clock. A late sender skips the periods it missed,
    as a car's sensor would (and as the firmware does), rather than catching up in a burst: a
    burst would squeeze a second of the feeder's time (an IMU gap, say) into a few
    milliseconds of the firmware's."""
    return start + (math.floor((time.monotonic() - start) / PERIOD) + 1) * PERIOD


def sleep_until(when):
    delay = when - time.monotonic()
    if delay > 0:
        time.sleep(delay)


def cmd_feed(args):
    sensors = Sensors(args.speed, args.yaw_rate)
    bus = open_bus(args.interface)
    start = time.monotonic()
    while True:
        t = time.monotonic() - start
        if t >= args.duration:
            break
        gap = args.imu_gap is not None and args.imu_gap[0] <= t < args.imu_gap[1]
        if not send_all(bus, sensors.frames(with_imu=not gap, with_speed=not args.no_speed)):
            try:
                bus.shutdown()
                bus = open_bus(args.interface)
            except Exception:  # the interface is gone for now; try again next period
                pass
        sleep_until(next_period(start))
    bus.shutdown()
    return 0


def cmd_client(args):
    speed, yaw_rate = 20.0, 0.1
    sensors = Sensors(speed, yaw_rate)
    bus = open_bus(args.interface)
    received = {name: [] for name in ("VSE_VELOCITY", "VSE_YAW_FORCE", "VSE_SIGMA",
                                      "VSE_STATUS", "VSE_DIAG")}
    bad_crc = 0
    periods = 0
    busy = {"sending": 0.0, "receiving or waiting": 0.0, "decoding": 0.0}
    start = time.monotonic()
    while time.monotonic() - start < args.duration:
        t0 = time.monotonic()
        send_all(bus, sensors.frames())
        t1 = time.monotonic()
        busy["sending"] += t1 - t0
        periods += 1
        deadline = next_period(start)
        # Read until the next period; when already late, what is queued, up to two cycles of
        # the firmware's output, then send again. A client that read only while it had time to
        # spare once read nothing in 3 s under a slow user-mode Linux, and one that read until
        # the queue was empty never sent again.
        budget = 12
        while budget > 0:
            t0 = time.monotonic()
            if t0 >= deadline:
                budget -= 1
            m = bus.recv(timeout=max(deadline - t0, 0.0))
            t1 = time.monotonic()
            busy["receiving or waiting"] += t1 - t0
            if m is None:
                break
            msg = BY_ID.get(m.arbitration_id)
            if msg is None or msg.name not in received:
                continue
            if not dbccodec.check(msg, m.data):
                bad_crc += 1
                continue
            received[msg.name].append(dbccodec.decode(msg, m.data))
            busy["decoding"] += time.monotonic() - t1
    elapsed = time.monotonic() - start
    print(f"     sent in {periods} of {math.ceil(elapsed / PERIOD)} periods (the others skipped, "
          f"late); time spent: " + ", ".join(f"{k} {v:.2f} s" for k, v in busy.items()))
    bus.shutdown()

    failures = []
    def expect(cond, text):
        print(("ok   " if cond else "FAIL ") + text)
        if not cond:
            failures.append(text)

    expect(bad_crc == 0, f"every output frame passes its E2E check ({bad_crc} failed)")
    for name, rows in received.items():
        expect(len(rows) > 50, f"{name}: {len(rows)} frames received")
    if received["VSE_VELOCITY"] and received["VSE_YAW_FORCE"] and received["VSE_STATUS"]:
        vel, yaw, status = (received["VSE_VELOCITY"][-1], received["VSE_YAW_FORCE"][-1],
                            received["VSE_STATUS"][-1])
        print(f"     last estimate: Vx {vel['Vx']:.3f} m/s, Vy {vel['Vy']:.3f} m/s, "
              f"beta {vel['Sideslip']:.4f} rad, r {yaw['YawRate']:.4f} rad/s, "
              f"validity 0x{int(status['Validity']):02X}, NIS {status['Nis']:.1f}")
        expect(abs(vel["Vx"] - speed) < 0.2, f"Vx {vel['Vx']:.3f} within 0.2 m/s of {speed}")
        expect(abs(yaw["YawRate"] - yaw_rate) < 0.01,
               f"yaw rate {yaw['YawRate']:.4f} within 0.01 rad/s of {yaw_rate}")
        expect(int(status["Validity"]) & 1 == 1, "the last status says the estimate is valid")
        expect(int(status["Technique"]) == 2, "technique MLP-RAEKF (2) reported")
    counters = [int(r["Counter"]) for r in received["VSE_VELOCITY"]]
    gaps = sum(1 for a, b in zip(counters, counters[1:]) if (b - a) % 15 != 1)
    expect(gaps == 0, f"VSE_VELOCITY alive counter consecutive ({gaps} gaps)")
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--interface", default="vcan0")
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("frame")
    f.add_argument("message")
    f.add_argument("--counter", type=int, default=0)
    f.add_argument("--set", action="append", default=[])
    f.add_argument("--raw", action="append", default=[])
    f.add_argument("--bad-crc", action="store_true")
    f.add_argument("--dlc", type=int)
    feed = sub.add_parser("feed")
    feed.add_argument("--duration", type=float, default=5.0)
    feed.add_argument("--imu-gap", type=float, nargs=2)
    feed.add_argument("--speed", type=float, default=20.0)
    feed.add_argument("--yaw-rate", type=float, default=0.1)
    feed.add_argument("--no-speed", action="store_true", help="leave VSE_SPEED to the caller")
    c = sub.add_parser("client")
    c.add_argument("--duration", type=float, default=3.0)
    args = ap.parse_args()
    return {"frame": cmd_frame, "feed": cmd_feed, "client": cmd_client}[args.cmd](args)


if __name__ == "__main__":
    sys.exit(main())
