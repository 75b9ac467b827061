#!/usr/bin/env python3
"""vse-eval's whole report (issue 3), one seed: every section is there; the two tables that
vary a setting (adapting both covariances or one; the adapted Q full or diagonal) agree with
the study's own tables: the column of the default setting, which the study runs, is the
summary's figure, and the other columns come from other filters (they differ from it); with
--q-form diagonal that column is the diagonal one; --stiffness-uncertainty reaches the study,
and the stiffness table's column for it is the study's; the sideslip NEES by the grip used
grows towards the limit;
and the noise-exact EKF's table agrees with the study, is consistent, and beats the default
tunables, and the same EKF told the truth's forces beats both.

  test_eval_report.py BUILD_DIR
"""
import concurrent.futures
import os
import subprocess
import sys
import tempfile
import unittest

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else "build/release"
EVAL = os.path.join(BUILD, "tools", "vse-eval")
ADAPTIVE = ("CM-RAEKF", "MLP-RAEKF", "CM-RAUKF", "MLP-RAUKF")
MANOEUVRES = ("sine", "dlc", "jturn", "fishhook", "slalom")
# The fixed UKF and the CM-RAUKF give the EKF's and the CM-RAEKF's figures: left out.
STIFFNESS_TECHNIQUES = ("EKF", "CM-RAEKF", "MLP-RAEKF", "MLP-RAUKF")


def section(text, title):
    start = text.index("\n## " + title)
    end = text.find("\n## ", start + 1)
    return text[start:] if end < 0 else text[start:end]


def rows(text):
    return [[c.strip() for c in line.strip("|").split("|")]
            for line in text.splitlines() if line.startswith("| ") and "---" not in line]


# The study's default report and the options whose reports the tests compare with it.
OPTIONS = {
    "default": (),
    "q-form": ("--q-form", "diagonal"),
    "stiffness": ("--stiffness-uncertainty", "0.05"),
    "r0-q0": ("--r0", "0.25,0.001,1", "--q0", "0.0001,1e-05,1e-05,25000,25000"),
    "lowest-friction": ("--lowest-friction", "0.3"),
}


def report(tmp, options):
    """vse-eval's report for one seed, with `options`."""
    path = os.path.join(tmp, "results.md")
    subprocess.run([EVAL, "--seeds", "1", "--no-timing", "--output", path, "--data",
                    os.path.join(tmp, "data"), *options], check=True, capture_output=True)
    with open(path) as f:
        return f.read()


class EvalReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # Two at a time, one a core: under AddressSanitizer a report takes about 30 s.
        cls.tmp = tempfile.TemporaryDirectory()
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            futures = {}
            for name, options in OPTIONS.items():
                os.mkdir(os.path.join(cls.tmp.name, name))
                futures[name] = pool.submit(report, os.path.join(cls.tmp.name, name), options)
            cls.reports = {name: f.result() for name, f in futures.items()}
        cls.text = cls.reports["default"]

    def test_every_section_is_there(self):
        for title in ("Matched truth", "Magic Formula truth", "Adapting one covariance",
                      "Adapted Q: full or diagonal", "Counting the tire model's error",
                      "Sideslip sigma against the grip used",
                      "Against a filter that knows the noise",
                      "Sensitivity", "Robustness"):
            self.assertIn("\n## " + title, self.text)

    def check_variant_table(self, title, techniques, frictions, main, others, text=None):
        """A table of study settings varied: one row per truth mode, manoeuvre, friction (the
        matched truth at 0.8 only) and technique; the study's own setting (column `main` of each
        "a / b / ..." cell) gives the summary's beta RMSE, and every other setting is another
        filter, so some figure differs."""
        text = text or self.text
        table = rows(section(text, title))[1:]  # without the header
        self.assertEqual(len(table), (1 + len(frictions)) * len(MANOEUVRES) * len(techniques))
        for mode, heading in (("matched", "Matched truth"),
                              ("Magic Formula", "Magic Formula truth")):
            summary = {}
            for r in rows(section(text, heading)):
                if len(r) == 10 and r[1] in ("0.8", "0.4"):
                    summary[(r[0], r[1], r[2])] = float(r[3].split("±")[0])
            for r in (r for r in table if r[0] == mode):
                self.assertIn(r[3], techniques)
                # columns 4-7: beta RMSE, r RMSE, NEES and beta NEES, each "a / b / ..."
                cells = [[float(v) for v in r[c].split(" / ")] for c in (4, 5, 6, 7)]
                self.assertAlmostEqual(cells[0][main] / summary[(r[1], r[2], r[3])], 1.0,
                                       delta=0.01, msg=r)
                for other in others:
                    self.assertTrue(any(c[other] != c[main] for c in cells), r)

    def test_one_covariance_table_agrees_with_the_study(self):
        # both / q / r at mu 0.8; q is the default
        self.check_variant_table("Adapting one covariance", ADAPTIVE, ("0.8",), 1, (0, 2))

    def test_q_form_table_agrees_with_the_study(self):
        # full / diagonal at both frictions; full is the default
        self.check_variant_table("Adapted Q: full or diagonal",
                                 ("CM-RAEKF", "CM-RAUKF", "MLP-RAUKF"), ("0.8", "0.4"), 0, (1,))

    def test_stiffness_table_agrees_with_the_study(self):
        # 0 / 0.05 / 0.1 at both frictions; 0 is the default. With Magic Formula tires at mu 0.8
        # counting the error makes the MLP-RAEKF's sideslip sigma honest (beta NEES, 1 if
        # consistent): well above 1 without, at most half that and below 3 at 0.1
        self.check_variant_table("Counting the tire model's error", STIFFNESS_TECHNIQUES,
                                 ("0.8", "0.4"), 0, (1, 2))
        for r in rows(section(self.text, "Counting the tire model's error"))[1:]:
            if r[0] == "Magic Formula" and r[1] in ("sine", "dlc") and r[2:4] == ["0.8",
                                                                                  "MLP-RAEKF"]:
                beta_nees = [float(v) for v in r[7].split(" / ")]
                self.assertGreater(beta_nees[0], 3.0, r)
                self.assertLess(beta_nees[2], 0.5 * beta_nees[0], r)
                self.assertLess(beta_nees[2], 3.0, r)

    def test_q_form_option_reaches_the_study(self):
        # --q-form diagonal: the study's tables run the diagonal form, the column it fills
        text = self.reports["q-form"]
        self.assertIn("--q-form diagonal", text.splitlines()[2])
        self.check_variant_table("Adapted Q: full or diagonal",
                                 ("CM-RAEKF", "CM-RAUKF", "MLP-RAUKF"), ("0.8", "0.4"), 1, (0,),
                                 text)

    def test_stiffness_uncertainty_option_reaches_the_study(self):
        # --stiffness-uncertainty 0.05: the header names it, and with Magic Formula tires at mu
        # 0.8 the MLP-RAEKF's sideslip sigma becomes honest (beta NEES, 1 if consistent)
        def beta_nees(text):
            for r in rows(section(text, "Magic Formula truth")):
                if len(r) == 10 and r[:3] == ["sine", "0.8", "MLP-RAEKF"]:
                    return float(r[7])
            self.fail("no Magic Formula sine row for the MLP-RAEKF")
        text = self.reports["stiffness"]
        self.assertIn("--stiffness-uncertainty 0.05", text.splitlines()[2])
        self.assertGreater(beta_nees(self.text), 5.0)
        self.assertLess(beta_nees(text), 3.0)
        # its column of the stiffness table is the study's
        self.check_variant_table("Counting the tire model's error", STIFFNESS_TECHNIQUES,
                                 ("0.8", "0.4"), 1, (0, 2), text)

    def test_r0_and_q0_options_reach_the_study(self):
        # --r0 at 100 times the default R0 (and --q0 at its default): the header and the setup
        # line name them, and the matched MLP-RAEKF, holding R at R0, sees innovations far
        # smaller than it expects (NIS, 3 if consistent); the noise-exact reference keeps its own
        # Q and R
        def nis(text):
            for r in rows(section(text, "Matched truth")):
                if len(r) == 10 and r[:3] == ["sine", "0.8", "MLP-RAEKF"]:
                    return float(r[8])
            self.fail("no matched sine row for the MLP-RAEKF")
        text = self.reports["r0-q0"]
        self.assertIn("--q0 0.0001,1e-05,1e-05,25000,25000 --r0 0.25,0.001,1", text.splitlines()[2])
        self.assertIn("Q0 = diag(0.0001,1e-05,1e-05,25000,25000) per 10 ms", text)
        self.assertIn("R0 = diag(0.25,0.001,1)", text)
        self.assertGreater(nis(self.text), 1.5)
        self.assertLess(nis(text), 0.3)
        def reference(text):
            table = rows(section(text, "Against a filter that knows the noise"))[1:]
            return [r[:4] for r in table]
        self.assertEqual(reference(text), reference(self.text))

    def grip_used_rows(self, text):
        """{(technique, S, lowest mu): [beta NEES by bin..., all]} and the bins' shares of the
        steps (%)."""
        table = rows(section(text, "Sideslip sigma against the grip used"))
        shares = [float(h.rsplit("(", 1)[1].split(" %")[0]) for h in table[0][3:-1]]
        grip = [r for r in table[1:] if len(r) == len(table[0])]
        return {(r[0], r[1], r[2]): [float(v) for v in r[3:]] for r in grip}, shares

    def test_grip_used_table(self):
        """The sideslip NEES by the grip used (Magic Formula truth, sine, DLC and slalom, both
        frictions): one row per technique of the stiffness table, S (0 and 0.1) and lowest mu (0
        and 0.4); the bins, the truth's, hold every step; the pooled mean lies among its bins'
        means. Without a lowest mu, sd_beta is honest far from the limit and ever less so
        towards it: every row's NEES grows from bin to bin, from near 1 (below 3) under a fifth
        of the grip to over 10 times that beyond 0.6. Allowing for the wet road, it is honest or
        on the safe side in every bin (below 2.5) and over all (below 1). With
        --stiffness-uncertainty 0.05 the table adds that S, and its other rows, then other
        filters than the study's, are the default report's."""
        table, shares = self.grip_used_rows(self.text)
        self.assertEqual(sorted(table), sorted((t, s, mu) for t in STIFFNESS_TECHNIQUES
                                               for s in ("0", "0.1") for mu in ("0", "0.4")))
        self.assertAlmostEqual(sum(shares), 100.0, delta=0.3)
        for key, nees in table.items():
            bins, pooled = nees[:-1], nees[-1]
            self.assertTrue(min(bins) <= pooled <= max(bins), key)
            if key[2] == "0":
                self.assertTrue(all(a < b for a, b in zip(bins, bins[1:])), key)
                self.assertLess(bins[0], 3.0, key)
                self.assertGreater(bins[3], 10.0 * bins[0], key)
            else:
                self.assertLess(max(bins), 2.5, key)
                self.assertLess(pooled, 1.0, key)
        with_s, with_s_shares = self.grip_used_rows(self.reports["stiffness"])
        self.assertEqual(with_s_shares, shares)
        self.assertEqual(sorted(with_s), sorted((t, s, mu) for t in STIFFNESS_TECHNIQUES
                                                for s in ("0", "0.05", "0.1")
                                                for mu in ("0", "0.4")))
        for key in table:
            self.assertEqual(with_s[key], table[key], key)

    def test_lowest_friction_by_road(self):
        """The grip table's runs by road at S = 0, lowest mu 0 / 0.4: one row per technique and
        road. Allowing for the wet road, every technique's beta RMSE is lower on both roads, and
        its beta NEES below 1 on both, where without it the wet road's is above 5."""
        table = [r for r in rows(section(self.text, "Sideslip sigma against the grip used"))
                 if len(r) == 6 and r[1] in ("0.8", "0.4")]
        self.assertEqual(sorted((r[0], r[1]) for r in table),
                         sorted((t, mu) for t in STIFFNESS_TECHNIQUES for mu in ("0.8", "0.4")))
        for r in table:
            beta, nees = ([float(v) for v in r[c].split(" / ")] for c in (2, 4))
            self.assertLess(beta[1], beta[0], r)
            self.assertLess(nees[1], 1.0, r)
            if r[1] == "0.4":
                self.assertGreater(nees[0], 5.0, r)

    def test_lowest_friction_option_reaches_the_study(self):
        """--lowest-friction 0.3: the header names it; the Magic Formula tables move and the
        matched ones, whose tires never saturate, do not; the grip table adds its rows."""
        text = self.reports["lowest-friction"]
        self.assertIn("--lowest-friction 0.3", text.splitlines()[2])
        self.assertIn("allowing for roads down to a friction of 0.3", text)
        for title, moves in (("Matched truth", False), ("Magic Formula truth", True)):
            same = section(text, title) == section(self.text, title)
            self.assertEqual(same, not moves, title)
        table, _ = self.grip_used_rows(text)
        self.assertEqual(sorted(table), sorted((t, s, mu) for t in STIFFNESS_TECHNIQUES
                                               for s in ("0", "0.1")
                                               for mu in ("0", "0.3", "0.4")))

    def test_noise_exact_table_agrees_with_the_study(self):
        """One row per manoeuvre (matched truth, mu 0.8): the noise-exact EKF's beta and r RMSE
        and NEES over the force-Q grid, the MLP-RAEKF's RMSE (the study's figures), and its
        ratios to the best of the grid. The reference must be what it claims: consistent (NEES
        within 20 % of 5 somewhere on the grid), and better than the default tunables over the
        whole run: its best beta and r RMSE are below the MLP-RAEKF's, and its r below the
        study's fixed EKF's, on every manoeuvre. The floor, the same EKF told the truth's axle
        forces, knows more still: its beta and r are below the best of the grid."""
        summary = {}
        for r in rows(section(self.text, "Matched truth")):
            if len(r) == 10 and r[1] == "0.8":
                summary[(r[0], r[2])] = (float(r[3].split("±")[0]), float(r[4].split("±")[0]))
        table = rows(section(self.text, "Against a filter that knows the noise"))[1:]
        self.assertEqual([r[0] for r in table], list(MANOEUVRES))
        for r in table:
            beta, yaw, nees = ([float(v) for v in r[c].split(" / ")] for c in (1, 2, 3))
            mlp = [float(v) for v in r[4].split(" / ")]
            ratios = [float(v) for v in r[5].split(" / ")]
            self.assertEqual([len(beta), len(yaw), len(nees)], [5, 5, 5], r)
            self.assertTrue(any(abs(n / 5.0 - 1.0) < 0.2 for n in nees), r)
            for i, grid in enumerate((beta, yaw)):
                self.assertAlmostEqual(mlp[i] / summary[(r[0], "MLP-RAEKF")][i], 1.0, delta=0.01,
                                       msg=r)
                self.assertAlmostEqual(ratios[i] / (mlp[i] / min(grid)), 1.0, delta=0.01, msg=r)
            self.assertGreater(min(ratios), 1.0, r)
            self.assertLess(min(yaw), summary[(r[0], "EKF")][1], r)
            self.assertEqual(len(r[6].split(" / ")), 2, r)
            told = [float(v) for v in r[7].split(" / ")]
            self.assertLess(told[0], min(beta), r)
            self.assertLess(told[1], min(yaw), r)


if __name__ == "__main__":
    unittest.main(verbosity=2)
