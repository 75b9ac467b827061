#!/usr/bin/env python3
"""The bare-metal demonstrations' host builds (firmware/app/boards/mps2: a CAN controller's path
into the loop, a recording in flash, the RAV4's compiled profile) publish what vse-firmware
publishes from the same frames: the same estimate, sigma and offset frames, bit for bit, compared
by the FNV-1a digest the demonstrations print (demo_support.hpp, EstimateFrameDigest).

- The double lane change (demo.cpp, MLP-RAEKF double) against the committed golden output of
  vse-firmware --replay tests/data/dlc_8s.candump --step-on imu.
- The RAV4 drive (car_demo.cpp, double) against vse-firmware --profile rav4.profile --replay on
  the whole bus, --step-on imu. Status and diagnostics are left out of the digest: they count the
  frames of other ids, which the demonstration's acceptance filter keeps out.

  test_board_demos_match_firmware.py BUILD_DIR
"""
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools", "dbc"))
import candump_decode  # noqa: E402
import dbccodec  # noqa: E402

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(ROOT, "build", "release")
BOARDS = os.path.join(BUILD, "firmware", "app", "boards", "mps2")
FIRMWARE = os.path.join(BUILD, "firmware", "vse-firmware")
# The frames EstimateFrameDigest mixes, by their names in vse's DBC.
_BY_NAME, _ = dbccodec.load(os.path.join(ROOT, "firmware", "protocol", "vse.dbc"))
ESTIMATE_IDS = tuple(_BY_NAME[name].id
                     for name in ("VSE_VELOCITY", "VSE_YAW_FORCE", "VSE_SIGMA", "VSE_OFFSETS"))


def digest(candump):
    value = 0x811C9DC5
    for _, fid, data in candump_decode.frames(candump):
        if fid in ESTIMATE_IDS:
            for byte in (*fid.to_bytes(4, "little"), len(data), *data):
                value = ((value ^ byte) * 0x01000193) & 0xFFFFFFFF
    return value


def demo_figures(program, run):
    """The key=value figures of one run ("vse demo: MLP-RAEKF, double") of a demonstration."""
    out = subprocess.run([program], capture_output=True, text=True, check=True).stdout
    block = out.split(f"vse demo: {run}\n", 1)[1].split("vse demo: ", 1)[0]
    return dict(token.split("=", 1) for token in block.split() if "=" in token)


class BoardDemosMatchFirmware(unittest.TestCase):
    def test_the_double_lane_change(self):
        golden = os.path.join(ROOT, "tests", "data", "dlc_8s.firmware_imu.golden.candump")
        figures = demo_figures(os.path.join(BOARDS, "vse-demo-host"), "MLP-RAEKF, double")
        print(f"double lane change: demo {figures['frames_digest']}, golden {digest(golden)}")
        self.assertEqual(int(figures["frames_digest"]), digest(golden))

    def test_the_rav4_drive_on_its_compiled_profile(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "rav4.candump")
            run = subprocess.run(
                [FIRMWARE, "--profile",
                 os.path.join(ROOT, "firmware", "profiles", "toyota-rav4", "rav4.profile"),
                 "--replay", os.path.join(ROOT, "tests", "data", "rav4", "bus0.candump.log"),
                 "--step-on", "imu", "--output", out],
                capture_output=True, text=True, check=True)
            firmware = digest(out)
        steps = [t.split("=")[1] for t in run.stderr.split() if t.startswith("steps=")][0]
        figures = demo_figures(os.path.join(BOARDS, "vse-car-demo-host"), "MLP-RAEKF, double")
        print(f"RAV4: demo {figures['steps']} steps, digest {figures['frames_digest']}; "
              f"vse-firmware {steps} steps, digest {firmware}")
        self.assertEqual(figures["steps"], steps)
        self.assertEqual(int(figures["frames_digest"]), firmware)


if __name__ == "__main__":
    unittest.main(verbosity=2)
