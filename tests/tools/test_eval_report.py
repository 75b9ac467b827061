#!/usr/bin/env python3
"""vse-eval's whole report (issue 3), one seed: every section is there, and the table that
compares adapting both covariances with adapting one is consistent with the study's own tables:
its "q" column (the default, which the study runs) is the summary's figure, and its "both" and
"r" columns come from filters that adapt something else (they differ from "q").

  test_eval_report.py BUILD_DIR
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else "build/release"
EVAL = os.path.join(BUILD, "tools", "vse-eval")
ADAPTIVE = ("CM-RAEKF", "MLP-RAEKF", "CM-RAUKF", "MLP-RAUKF")
MANOEUVRES = ("sine", "dlc", "jturn", "fishhook", "slalom")


def section(text, title):
    start = text.index("\n## " + title)
    end = text.find("\n## ", start + 1)
    return text[start:] if end < 0 else text[start:end]


def rows(text):
    return [[c.strip() for c in line.strip("|").split("|")]
            for line in text.splitlines() if line.startswith("| ") and "---" not in line]


class EvalReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        report = os.path.join(cls.tmp.name, "results.md")
        subprocess.run([EVAL, "--seeds", "1", "--no-timing", "--output", report, "--data",
                        os.path.join(cls.tmp.name, "data")], check=True, capture_output=True)
        with open(report) as f:
            cls.text = f.read()

    def test_every_section_is_there(self):
        for title in ("Matched truth", "Magic Formula truth", "Adapting one covariance",
                      "Sensitivity", "Robustness"):
            self.assertIn("\n## " + title, self.text)

    def test_one_covariance_table_agrees_with_the_study(self):
        table = rows(section(self.text, "Adapting one covariance"))[1:]  # without the header
        self.assertEqual(len(table), 2 * len(MANOEUVRES) * len(ADAPTIVE))
        for mode, title in (("matched", "Matched truth"), ("Magic Formula", "Magic Formula truth")):
            summary = {}
            for r in rows(section(self.text, title)):
                if len(r) == 10 and r[1] == "0.8":
                    summary[(r[0], r[2])] = float(r[3].split("±")[0])
            for r in (r for r in table if r[0] == mode):
                # columns 3-5: beta RMSE, r RMSE and NEES, each "both / q / r"
                cells = [[float(v) for v in r[c].split(" / ")] for c in (3, 4, 5)]
                self.assertAlmostEqual(cells[0][1] / summary[(r[1], r[2])], 1.0, delta=0.01,
                                       msg=r)
                for other in (0, 2):  # both and r: another filter, so some figure differs
                    self.assertTrue(any(c[other] != c[1] for c in cells), r)


if __name__ == "__main__":
    unittest.main(verbosity=2)
