#!/usr/bin/python3
"""tools/analysis/noise_identifiability.py (issue 2 point 3): its systems are the C++ tests' own,
and the figures docs/estimator.md ("Identifiability") quotes still hold.

- Its matrices mirror test::LinearModel (tests/test_support.hpp), the coupled system's couplings
  (coupledModel, tests/noise_adaptation_test.cpp) and the tests' true Q and R: read from the C++
  sources here, so that a change there that the script does not follow fails.
- "test": one lag-0 direction is blind (Q(4,4) shares an innovation variance with Q(2,2)) and the
  random walks' Cramer-Rao bound at 30,000 steps is beyond the 20 % the issue asks.
- "coupled": every direction is seen, and the bound is well inside 20 % at 300,000 steps.
- "seen" (the coupled system with the random walks measured too): likewise.
- Which diagonal-Q law settles at the truth, as the C++ tests find: on "coupled" CM and the
  MLP-EKF do and the EM form never moves two directions; on "seen" the EM form does and CM and
  the MLP-EKF have a direction they run away along.
"""
import os
import re
import sys
import unittest

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools", "analysis"))
import noise_identifiability as ni  # noqa: E402


def read(path):
    with open(os.path.join(ROOT, path)) as f:
        return f.read()


def numbers(text):
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d*)?(?:e-?\d+)?", text)]


def cpp_matrix(source, name, rows, cols):
    """The comma initialiser `name << a, b, ...;` of a fixed-size Eigen matrix."""
    body = re.search(r"\b" + name + r" <<(.*?);", source, re.S).group(1)
    body = re.sub(r"//[^\n]*", "", body)
    return np.array(numbers(body)).reshape(rows, cols)


def with_entries(matrix, source, name):
    """`matrix` with the entries of the C++ table `name[][3] = {{row, column, value}, ...}` set."""
    body = re.search(r"\b" + name + r"\[\]\[3\] = \{(.*?)\};", source, re.S).group(1)
    out = matrix.copy()
    for i, j, v in np.array(numbers(body)).reshape(-1, 3):
        out[int(i), int(j)] = v
    return out


def analyse(system, steps):
    ni.A, ni.Q_TRUE, ni.H = ni.SYSTEMS[system]
    singular_values = np.linalg.svd(ni.lag0_sensitivity(), compute_uv=False)
    return singular_values, ni.whittle_relative_sd(steps)


def law_rates(system):
    ni.A, ni.Q_TRUE, ni.H = ni.SYSTEMS[system]
    return {law: np.sort(ev.real) for law, ev in ni.diagonal_law_rates().items()}


class MirrorsTheCppTests(unittest.TestCase):
    def test_matrices(self):
        support = read("tests/test_support.hpp")
        adaptation = read("tests/noise_adaptation_test.cpp")
        A = cpp_matrix(support, "A", 5, 5)
        np.testing.assert_array_equal(ni.SYSTEMS["test"][0], A)
        C = cpp_matrix(support, "C", 3, 5)
        np.testing.assert_array_equal(ni.SYSTEMS["test"][2], C)
        np.testing.assert_array_equal(ni.SYSTEMS["coupled"][2], C)
        coupled = with_entries(A, adaptation, "couplings")
        np.testing.assert_array_equal(ni.SYSTEMS["coupled"][0], coupled)
        np.testing.assert_array_equal(ni.SYSTEMS["seen"][0], coupled)
        np.testing.assert_array_equal(ni.SYSTEMS["seen"][2], with_entries(C, adaptation, "columns"))
        np.testing.assert_array_equal(ni.SYSTEMS["seen"][1], np.full(5, 1e-3))
        true_q = re.search(r"kTrueQ\[5\] = \{(.*?)\}", adaptation).group(1)
        np.testing.assert_array_equal(ni.SYSTEMS["test"][1], numbers(true_q))
        self.assertIn("Vec5::Constant(1e-3)", adaptation)  # the coupled system's Q
        np.testing.assert_array_equal(ni.SYSTEMS["coupled"][1], np.full(5, 1e-3))
        true_r = re.search(r"kTrueR\[3\] = \{(.*?)\}", adaptation).group(1)
        np.testing.assert_array_equal(np.diag(ni.R), numbers(true_r))


class DocumentedFigures(unittest.TestCase):
    def test_the_test_system_hides_the_random_walks(self):
        sv, crb = analyse("test", 30000)
        self.assertLess(sv[4], 1e-8 * sv[0])  # blind: no lag-0 method can see it
        self.assertLess(sv[3], 1e-3 * sv[0])  # Q(3,3), through a coupling of 0.01
        self.assertGreater(sv[2], 0.1 * sv[0])
        self.assertTrue(np.all(crb[:3] < 0.05))
        self.assertGreater(crb[3], 0.2)  # beyond any estimator's 20 % in the test's run
        self.assertGreater(crb[4], 0.2)

    def test_the_coupled_system_shows_every_diagonal(self):
        sv, crb = analyse("coupled", 300000)
        self.assertGreater(sv[4], 0.03)
        self.assertTrue(np.all(crb < 0.05), crb)

    def test_the_seen_system_shows_every_diagonal(self):
        sv, crb = analyse("seen", 300000)
        self.assertGreater(sv[4], 0.03)
        self.assertTrue(np.all(crb < 0.05), crb)

    def test_which_diagonal_law_settles_where(self):
        coupled, seen = law_rates("coupled"), law_rates("seen")
        self.assertGreater(coupled["K"][0], 0.005)  # CM and the MLP-EKF settle
        self.assertLess(np.max(np.abs(coupled["EM"][:2])), 1e-9)  # two directions never move
        self.assertGreater(coupled["EM"][2], 1e-3)
        self.assertLess(seen["K"][0], 0.0)  # a direction CM and the MLP-EKF run away along
        self.assertGreater(seen["EM"][0], 0.0)  # the EM form settles


if __name__ == "__main__":
    unittest.main()
