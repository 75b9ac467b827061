#!/usr/bin/env python3
"""Issue 7 points 2 and 3 offline: vse-firmware replays the RAV4's whole log with the RAV4
profile. Every frame is accounted for, the estimates on its output are finite and valid
throughout, the mean NIS and the gated fraction are reported, and the learned yaw-rate offset is
within 0.1 deg/s of what straight driving shows. The default (the MLP-RAEKF adapting Q) follows
the car's speed more closely than the same technique adapting Q and R as the paper does.

  test_rav4_replay.py BUILD_DIR
"""
import bisect
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "real-data"))
import rav4_log  # noqa: E402
import dbccodec  # noqa: E402  (rav4_log put tools/dbc on the path)
import candump_decode  # noqa: E402

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(ROOT, "build", "release")
FIRMWARE = os.path.join(BUILD, "firmware", "vse-firmware")
VSE_DBC = os.path.join(ROOT, "firmware", "protocol", "vse.dbc")


def replay(out, *extra):
    run = subprocess.run([FIRMWARE, "--profile", rav4_log.PROFILE, "--replay", rav4_log.LOG,
                          "--output", out, *extra], capture_output=True, text=True, check=True)
    by_name, by_id = dbccodec.load(VSE_DBC)
    decoded = {}
    for t, fid, data in candump_decode.frames(out):
        msg = by_id[fid]
        decoded.setdefault(msg.name, []).append((t, dbccodec.decode(msg, data)))
    return run.stderr, decoded


def speed_error_rms(velocity, rows):
    """RMS of Vx on the bus minus the latest SPEED sample, after the first second."""
    times = [r[0] for r in rows]
    errors = []
    for t, v in velocity[100:]:
        i = bisect.bisect_right(times, t) - 1
        if i >= 0:
            errors.append(v["Vx"] - rows[i][2])
    return math.sqrt(sum(e * e for e in errors) / len(errors))


def summary(stderr):
    values = {}
    for token in stderr.split():
        if "=" in token:
            key, value = token.split("=", 1)
            values[key] = value
    return values


class Rav4Replay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        stderr, cls.decoded = replay(os.path.join(cls.tmp.name, "out.candump"))
        print(stderr, end="")
        cls.counters = summary(stderr)
        cls.rows = rav4_log.inputs()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def n(self, key):
        return int(self.counters[key])

    def test_every_frame_is_accounted_for(self):
        c = self.counters
        self.assertEqual(c["balanced"], "yes")
        self.assertEqual(self.n("received"), 53800)
        rejected = sum(int(v) for k, v in c.items() if k.startswith("rejected_"))
        self.assertEqual(self.n("accepted") + rejected, 53800)
        # 3 messages of the 90 on the bus feed the estimator; the rest are unused ids.
        self.assertEqual(self.n("accepted"), 4914 + 4969 + 2480)
        self.assertEqual(self.n("rejected_unknown_id"), 53800 - 4974 - 4974 - 2487)
        # The frames the data set shortened (tests/data/rav4/NOTICE.md): 60 + 5 + 7.
        self.assertEqual(self.n("rejected_length"), 72)
        self.assertEqual(self.n("rejected_crc"), 0, "every SPEED checksum passes")

    def test_estimates_are_finite_and_valid_throughout(self):
        velocity = self.decoded["VSE_VELOCITY"]
        yaw = self.decoded["VSE_YAW_FORCE"]
        status = self.decoded["VSE_STATUS"]
        self.assertEqual(len(velocity), self.n("steps"))
        self.assertGreater(len(velocity), 5900, "the whole 60 s at 100 Hz")
        for name, frames in (("VSE_VELOCITY", velocity), ("VSE_YAW_FORCE", yaw)):
            for t, values in frames:
                for signal, v in values.items():
                    self.assertIsNotNone(v, f"{name}.{signal} not available at {t}")
        valid = [int(v["Validity"]) & 1 for _, v in status]
        first_valid = valid.index(1)
        self.assertLess(first_valid, 5, "valid from the first steps")
        self.assertTrue(all(valid[first_valid:]), "valid throughout")
        self.assertEqual(max(int(v["ResetCount"]) for _, v in status), 0)
        # Vx stays within the drive's speed range (8.2..20.3 m/s).
        measured = [r[2] for r in self.rows]
        speeds = [v["Vx"] for _, v in velocity]
        self.assertGreater(min(speeds[10:]), min(measured) - 0.5)
        self.assertLess(max(speeds), max(measured) + 0.5)

    def test_the_default_follows_the_speed_better_than_adapting_both(self):
        _, both = replay(os.path.join(self.tmp.name, "both.candump"), "--adapt-noise", "both")
        default = speed_error_rms(self.decoded["VSE_VELOCITY"], self.rows)
        paper = speed_error_rms(both["VSE_VELOCITY"], self.rows)
        print(f"RMS(Vx - speed): default (adapts Q) {default:.3f} m/s, adapting both {paper:.3f} m/s")
        self.assertLess(default, 0.1)
        self.assertLess(default, paper)

    def test_nis_and_gating_are_reported(self):
        self.assertGreater(self.n("steps_with_measurements"), 4000)
        self.assertGreater(float(self.counters["nis_mean"]), 0.0)
        fraction = float(self.counters["gated_fraction"])
        self.assertGreaterEqual(fraction, 0.0)
        self.assertLess(fraction, 1.0)

    def test_yaw_rate_offset_matches_straight_driving(self):
        mean, intercept, share = rav4_log.straight_yaw_offset(self.rows)
        learned = float(self.counters["yaw_rate_offset_deg_s"])
        on_bus = self.decoded["VSE_OFFSETS"][-1][1]["YawRateOffset"] * 57.29577951308232
        print(f"yaw-rate offset: learned {learned:.3f} deg/s (bus {on_bus:.3f}); straight driving "
              f"shows {mean:.3f} (mean, {share:.0%} of the drive) and {intercept:.3f} (intercept)")
        self.assertAlmostEqual(on_bus, learned, delta=1e-3)
        self.assertEqual(self.counters["offset_state"], "2", "learned")
        self.assertLess(abs(learned - mean), 0.1)
        self.assertLess(abs(learned - intercept), 0.1)
        self.assertLess(abs(mean + 0.36), 0.05, "the README's -0.36 deg/s")


if __name__ == "__main__":
    unittest.main(verbosity=2)
