#!/usr/bin/python3
"""vse-estimate --noise-columns: the Q and R diagonals it appends are the ones the technique ran
with, and asking for them changes nothing else.

- Without the option the output is the same, cell for cell, as the first 15 columns with it.
- The fixed EKF reports Q0 and R0 (config.hpp defaultConfig) on every row.
- The MLP-RAEKF (the default, adapting Q) starts at Q0, moves it within NoiseBounds' floors and
  ceilings, and keeps R at R0; with --adapt-noise r it is the other way round.

    test_estimate_noise_columns.py BUILD_DIR
"""
import csv
import io
import math
import os
import re
import subprocess
import sys
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
LOG = os.path.join(ROOT, "tests", "data", "example_sine.csv")
Q_COLUMNS = ["q_vx", "q_vy", "q_r", "q_fxf", "q_fxr"]
R_COLUMNS = ["r_vx", "r_r", "r_ay"]
BUILD = None


def config_array(name):
    """A `std::array<double, N> name = {...};` default of firmware's config.hpp."""
    with open(os.path.join(ROOT, "firmware", "include", "vse", "estimator", "config.hpp")) as f:
        body = re.search(r"\b" + name + r" = \{([^}]*)\}", f.read()).group(1)
    return [float(v) for v in body.split(",")]


def estimate(*args):
    run = subprocess.run([os.path.join(BUILD, "tools", "vse-estimate"), "--quiet", *args, LOG],
                         capture_output=True, text=True, check=True)
    return run.stdout


def rows(text):
    return list(csv.DictReader(io.StringIO(text)))


def column(table, names):
    return [[float(row[n]) for n in names] for row in table]


def same(a, b):
    return all(math.isclose(x, y, rel_tol=1e-12) for x, y in zip(a, b))


class NoiseColumns(unittest.TestCase):
    q0 = config_array("q0")
    r0 = config_array("r0")
    floor = config_array("q_floor")
    ceiling = config_array("q_ceiling")

    def test_the_other_columns_are_unchanged(self):
        plain = estimate().splitlines()
        wide = estimate("--noise-columns").splitlines()
        self.assertEqual(len(plain), len(wide))
        self.assertEqual(wide[0].split(",")[15:], Q_COLUMNS + R_COLUMNS)
        for a, b in zip(plain, wide):
            self.assertEqual(a.split(","), b.split(",")[:15])

    def test_the_fixed_ekf_reports_q0_and_r0(self):
        table = rows(estimate("--adapt", "none", "--noise-columns"))
        self.assertTrue(all(same(q, self.q0) for q in column(table, Q_COLUMNS)))
        self.assertTrue(all(same(r, self.r0) for r in column(table, R_COLUMNS)))

    def check_adapts(self, table, names, start, bounds=None):
        """The columns `names` start at `start` and move on most rows, within `bounds`."""
        series = column(table, names)
        self.assertTrue(same(series[0], start), series[0])
        moved = [row for row in series if not same(row, start)]
        self.assertGreater(len(moved), len(series) // 2, "adapted on most rows")
        for row in series if bounds else []:
            for v, lo, hi in zip(row, *bounds):
                self.assertTrue(lo <= v <= hi, (v, lo, hi))

    def test_the_mlp_raekf_adapts_q_and_holds_r(self):
        table = rows(estimate("--noise-columns"))
        self.check_adapts(table, Q_COLUMNS, self.q0, (self.floor, self.ceiling))
        self.assertTrue(all(same(r, self.r0) for r in column(table, R_COLUMNS)))

    def test_adapting_r_holds_q(self):
        table = rows(estimate("--adapt-noise", "r", "--noise-columns"))
        self.check_adapts(table, R_COLUMNS, self.r0)
        self.assertTrue(all(same(q, self.q0) for q in column(table, Q_COLUMNS)))


if __name__ == "__main__":
    BUILD = sys.argv.pop(1)
    unittest.main()
