"""Tests of the DBC generator's parser and the Python codec (tools/dbc), standard library only:
  python3 -m unittest tests/tools/test_dbc_tools.py"""
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "dbc"))
import dbc2cpp  # noqa: E402
import dbccodec  # noqa: E402

VSE_DBC = os.path.join(ROOT, "firmware", "protocol", "vse.dbc")
RAV4_DBC = os.path.join(ROOT, "firmware", "profiles", "toyota-rav4", "toyota_new_mc_pt_generated.dbc")


def parse(path):
    with open(path, encoding="latin-1") as f:
        return dbc2cpp.parse(f.read())


class VseDbc(unittest.TestCase):
    def test_messages_cycle_times_and_e2e_ids(self):
        msgs = {m.name: m for m in parse(VSE_DBC)}
        self.assertEqual(len(msgs), 9)
        for m in msgs.values():
            self.assertEqual(m.cycle_ms, 10, m.name)
            self.assertIsNotNone(m.data_id, m.name)
            self.assertEqual([s.name for s in m.signals[:2]], ["CRC", "Counter"], m.name)
        swa = msgs["VSE_STEERING"].signals[2]
        self.assertEqual((swa.start, swa.length, swa.order, swa.signed), (23, 16, "kMotorola", True))
        self.assertEqual(swa.invalid_raw, -32768)
        diag = msgs["VSE_DIAG"]
        self.assertEqual([s.mux for s in diag.signals[2:5]], [-2, 0, 0])


class RealWorldDbc(unittest.TestCase):
    def test_rav4_dbc_parses_with_motorola_signed_and_skipped_sections(self):
        msgs = {m.name: m for m in parse(RAV4_DBC)}
        self.assertEqual(len(msgs), 58)
        steer = {s.name: s for s in msgs["STEER_ANGLE_SENSOR"].signals}
        a = steer["STEER_ANGLE"]
        self.assertEqual((a.start, a.length, a.order, a.signed, a.factor), (3, 12, "kMotorola", True, 1.5))
        kin = {s.name: s for s in msgs["KINEMATICS"].signals}
        self.assertAlmostEqual(kin["YAW_RATE"].offset, -125.0)
        self.assertIsNone(msgs["KINEMATICS"].data_id)
        # [0|65535] on a 10-bit scaled signal is a placeholder, not a range (as in the C++ reader).
        self.assertEqual((kin["ACCEL_Y"].minimum, kin["ACCEL_Y"].maximum), (0.0, 0.0))
        self.assertEqual((steer["STEER_ANGLE"].minimum, steer["STEER_ANGLE"].maximum), (-500.0, 500.0))
        encoder = {s.name: s for s in msgs["SPEED"].signals}["ENCODER"]
        self.assertEqual((encoder.minimum, encoder.maximum), (0.0, 255.0))

    def test_header_generation_succeeds(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "rav4.hpp")
            subprocess.run([sys.executable, os.path.join(ROOT, "tools", "dbc", "dbc2cpp.py"),
                            RAV4_DBC, "--header", out, "--namespace", "rav4"], check=True)
            with open(out) as f:
                text = f.read()
            self.assertIn("kSteerAngleSensor{\"STEER_ANGLE_SENSOR\", 0x25u", text)


class MalformedDbc(unittest.TestCase):
    def test_a_broken_signal_line_is_an_error_with_its_statement(self):
        with self.assertRaises(dbc2cpp.DbcError) as e:
            dbc2cpp.parse('BO_ 256 X: 8 N\n SG_ A : 0|8@1+ (1,0) [0|255 "" N\n')
        self.assertIn("malformed SG_", str(e.exception))

    def test_a_signal_beyond_eight_bytes_is_an_error(self):
        with self.assertRaises(dbc2cpp.DbcError):
            dbc2cpp.parse('BO_ 256 X: 8 N\n SG_ A : 60|8@1+ (1,0) [0|255] "" N\n')

    def test_multi_line_comments_and_unknown_sections_are_skipped(self):
        msgs = dbc2cpp.parse('VERSION ""\nBO_ 1 X: 8 N\n SG_ A : 0|8@1+ (1,0) [0|255] "" N\n'
                             'CM_ SG_ 1 A "two\nlines; with a semicolon";\nSIG_VALTYPE_ 1 A : 1;\n'
                             'BA_DEF_ BO_ "Foo" STRING ;\nBO_TX_BU_ 1 : N;\n')
        self.assertEqual(len(msgs), 1)
        self.assertEqual(msgs[0].signals[0].name, "A")


class PythonCodec(unittest.TestCase):
    def test_crc_check_values_and_e2e_vectors(self):
        self.assertEqual(dbccodec.crc8_j1850(b"123456789"), 0x37)
        self.assertEqual(dbccodec.crc8_j1850(b"123456789", 0xFF) ^ 0xFF, 0x4B)

        class Msg:
            data_id = 0x123
        self.assertEqual(bytes(dbccodec.protect(Msg, bytearray(8), 0)).hex(), "cc00000000000000")
        self.assertEqual(bytes(dbccodec.protect(Msg, bytearray(8), 1)).hex(), "9101000000000000")

    def test_round_trip_of_every_vse_signal(self):
        by_name, _ = dbccodec.load(VSE_DBC)
        for msg in by_name.values():
            for sig in msg.signals:
                if sig.mux >= 0:
                    continue
                for v in (sig.minimum, sig.maximum):
                    data = dbccodec.encode(msg, {sig.name: v})
                    self.assertAlmostEqual(dbccodec.decode(msg, data)[sig.name], v,
                                           delta=sig.factor / 2, msg=f"{msg.name}.{sig.name}")


if __name__ == "__main__":
    unittest.main()
