"""The RAV4 log's inputs decoded independently of the firmware (Python's dbccodec, the car's
DBC), and what straight driving shows about the yaw-rate sensor's offset. Shared by the replay
test (tests/tools/test_rav4_replay.py) and the report (tools/real-data/report.py)."""
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "dbc"))
import candump_decode  # noqa: E402
import dbccodec  # noqa: E402

LOG = os.path.join(ROOT, "tests", "data", "rav4", "bus0.candump.log")
DBC = os.path.join(ROOT, "firmware", "profiles", "toyota-rav4", "toyota_new_mc_pt_generated.dbc")
PROFILE = os.path.join(ROOT, "firmware", "profiles", "toyota-rav4", "rav4.profile")
STEERING_RATIO = 16.88
WHEELBASE = 2.65


def inputs(log=LOG):
    """One row per full-length KINEMATICS frame, with the latest steering and speed, in the
    car's own signs: t (s), handwheel (deg), speed (m/s), yaw (deg/s), accel_y, accel_x (m/s^2)."""
    _, by_id = dbccodec.load(DBC)
    steer = speed = None
    rows = []
    for t, fid, data in candump_decode.frames(log):
        if len(data) != by_id[fid].dlc if fid in by_id else True:
            continue
        if fid == 0x25:
            v = dbccodec.decode(by_id[fid], data)
            steer = v["STEER_ANGLE"] + v["STEER_FRACTION"]
        elif fid == 0xB4:
            speed = dbccodec.decode(by_id[fid], data)["SPEED"] / 3.6
        elif fid == 0x24 and steer is not None and speed is not None:
            v = dbccodec.decode(by_id[fid], data)
            rows.append((t, steer, speed, v["YAW_RATE"], v["ACCEL_Y"], v["ACCEL_X"]))
    return rows


def straight_yaw_offset(rows, max_handwheel_deg=0.5, min_speed=5.0):
    """Mean yaw rate (deg/s) while the handwheel is within +-max_handwheel_deg at speed, and the
    zero-steering intercept of a straight-line fit of yaw rate on speed * road-wheel angle over
    the whole drive: two readings of what straight driving shows."""
    straight = [r[3] for r in rows if abs(r[1]) <= max_handwheel_deg and r[2] >= min_speed]
    mean = sum(straight) / len(straight)
    xs = [r[2] * math.radians(r[1]) / STEERING_RATIO for r in rows]
    ys = [r[3] for r in rows]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return mean, my - slope * mx, len(straight) / len(rows)
