"""The failure rule of tools/evaluate: resets, pose-time coverage after the
first seconds, and the per-run figures and tables that show them."""

import contextlib
import csv
import io
import json
import math
import os
import tempfile
import unittest

import numpy as np

import synthetic as S
from evaluation import cli, repeats
from evaluation.metrics import evaluate_trajectory, pose_coverage
from evaluation.tum_io import Tum

RESET = "position jump of 2.46 m in one solve"


def run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


def tum(stamps, xyz, rots):
    return Tum(np.asarray(stamps, float), np.asarray(xyz, float), S.quats(rots), "mem")


class PoseCoverageTest(unittest.TestCase):
    def test_full_gap_late_start_and_early_end(self):
        t = np.arange(0.0, 30.0 + 1e-9, 0.05)
        self.assertAlmostEqual(pose_coverage(t, 0.0, 30.0), 1.0, places=9)
        gap = t[(t < 10.0) | (t >= 20.0)]
        # [3, 30] minus the 10 s hole (the pose at 9.95 s reaches to 20 s: not counted)
        self.assertAlmostEqual(pose_coverage(gap, 0.0, 30.0), (27.0 - 10.05) / 27.0, places=9)
        self.assertAlmostEqual(pose_coverage(t[t >= 10.0], 0.0, 30.0), 20.0 / 27.0, places=9)
        self.assertAlmostEqual(pose_coverage(t[t <= 20.0], 0.0, 30.0), 17.0 / 27.0, places=9)

    def test_skip_start(self):
        t = np.arange(2.5, 30.0 + 1e-9, 0.05)
        self.assertAlmostEqual(pose_coverage(t, 0.0, 30.0, skip_start=3.0), 1.0, places=9)
        self.assertAlmostEqual(pose_coverage(t, 0.0, 30.0, skip_start=0.0), 27.5 / 30.0, places=9)

    def test_gap_tolerance(self):
        # 10 Hz with one 0.4 s gap (below 0.5 s: covered) and one 0.8 s gap
        t = np.concatenate([np.arange(0.0, 10.0, 0.1), np.arange(10.3, 15.0, 0.1),
                            np.arange(15.7, 20.0, 0.1)])
        cov = pose_coverage(t, 0.0, t[-1], skip_start=0.0)
        self.assertAlmostEqual(cov, 1.0 - 0.8 / t[-1], places=6)
        self.assertAlmostEqual(pose_coverage(t, 0.0, t[-1], 0.0, tolerance=1.0), 1.0, places=9)

    def test_degenerate(self):
        self.assertEqual(pose_coverage([], 0.0, 30.0), 0.0)
        self.assertEqual(pose_coverage([5.0], 0.0, 30.0), 0.0)
        self.assertTrue(math.isnan(pose_coverage([0.0, 1.0], 0.0, 2.0, skip_start=3.0)))


class TrajectoryCoverageRuleTest(unittest.TestCase):
    def setUp(self):
        self.rng = np.random.default_rng(5)
        self.t, self.xyz, self.rots = S.ground_truth(n=600, dt=0.05)   # 30 s
        self.gt = tum(self.t, self.xyz, self.rots)

    def est(self, keep):
        r, t = S.random_se3(self.rng)
        exyz, erots = S.transformed(self.xyz[keep], self.rots[keep], r, t)
        return tum(self.t[keep], exyz, erots)

    def test_gap_fails_full_passes(self):
        rel = self.t - self.t[0]
        gap = evaluate_trajectory(self.est((rel < 10) | (rel >= 20)), self.gt, min_coverage=0.95)
        self.assertFalse(gap.ok)
        self.assertLess(gap.ate_rmse, 1e-6)     # a perfect ATE does not save it
        self.assertIn("poses for 63 % of the sequence after its first 3 s (< 95 %)", gap.reason)
        full = evaluate_trajectory(self.est(slice(None)), self.gt, min_coverage=0.95)
        self.assertTrue(full.ok, full.reason)
        self.assertAlmostEqual(full.pose_coverage, 1.0, places=9)
        # without min_coverage the figure is reported but not judged
        self.assertTrue(evaluate_trajectory(self.est((rel < 10) | (rel >= 20)), self.gt).ok)

    def test_reason_does_not_round_up_to_the_limit(self):
        rel = self.t - self.t[0]
        # last pose at 28.60 s: 25.60 of 26.95 s = 94.99 %, which rounds to 95
        res = evaluate_trajectory(self.est(rel <= 28.63), self.gt, min_coverage=0.95)
        self.assertAlmostEqual(res.pose_coverage, 25.6 / 26.95, places=9)
        self.assertFalse(res.ok)
        self.assertIn("poses for 94.9 % ", res.reason)


class CliFailureRuleTest(unittest.TestCase):
    """tools/evaluate on one 30 s sequence with runs of each kind."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        rng = np.random.default_rng(9)
        t, xyz, rots = gt = S.ground_truth(n=600, dt=0.05)
        rel = t - t[0]
        cls.seq = os.path.join(cls.tmp.name, "ecmd_street_high_s1000")
        S.write_gt(os.path.join(cls.seq, "groundtruth.txt"), *gt)

        def run(name, keep, summary):
            sub = (t[keep], xyz[keep], rots[keep])
            return S.make_run(cls.seq, name, rng, noise=0.01, gt=sub, summary=summary)

        ok = {"initialized": True, "resets": 0, "reset_reasons": [], "time_to_initialize_s": 1.5}
        cls.runs = {
            "full": run("full", slice(None), dict(ok, mode="off")),
            "reset": run("reset", slice(None), dict(ok, mode="residual", resets=1,
                                                    reset_reasons=[RESET])),
            "gap": run("gap", (rel < 10) | (rel >= 20), dict(ok, mode="events")),
            "late": run("late", rel >= 2.5, dict(ok, mode="late")),
            "never": run("never", slice(None), {"mode": "never", "initialized": False,
                                                "time_to_initialize_s": -1.0}),
        }

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def evaluate(self, *extra, runs=None):
        out = tempfile.mkdtemp(dir=self.tmp.name)
        paths = [self.runs[k] for k in (runs or self.runs)]
        rc, stdout, err = run_cli(["--out", out, "--no-plots", *extra, *paths])
        self.assertEqual(rc, 0, err)
        with open(os.path.join(out, "results.json")) as f:
            res = json.load(f)
        with open(os.path.join(out, "runs.csv")) as f:
            rows = list(csv.DictReader(f))
        return {r["mode"]: r for r in res["runs"]}, {r["mode"]: r for r in rows}, stdout

    def test_reset_fails_with_its_reason(self):
        by, rows, _ = self.evaluate()
        self.assertEqual(by["residual"]["status"], "fail")
        self.assertIn(f"1 reset ({RESET})", by["residual"]["reason"])
        self.assertEqual(by["residual"]["resets"], 1)
        self.assertEqual(rows["residual"]["resets"], "1")
        self.assertEqual(by["off"]["status"], "ok", by["off"]["reason"])
        by, _, _ = self.evaluate("--allow-resets", runs=["reset"])
        self.assertEqual(by["residual"]["status"], "ok", by["residual"]["reason"])

    def test_gap_fails_on_coverage_full_passes(self):
        by, rows, _ = self.evaluate()
        self.assertEqual(by["events"]["status"], "fail")
        self.assertIn("poses for 63 % of the sequence after its first 3 s (< 95 %)",
                      by["events"]["reason"])
        # ground truth 0..29.95 s: [3, 29.95] less the 10.05 s without a pose
        self.assertAlmostEqual(by["events"]["pose_coverage"], (26.95 - 10.05) / 26.95, places=6)
        self.assertAlmostEqual(float(rows["events"]["pose_coverage"]), 0.627087, places=5)
        self.assertAlmostEqual(by["off"]["pose_coverage"], 1.0, places=6)
        # the old span coverage is still there (first to last matched pose)
        self.assertAlmostEqual(by["events"]["trajectory"]["coverage"], 1.0, places=6)
        by, _, _ = self.evaluate("--min-coverage", "0.5", runs=["gap"])
        self.assertEqual(by["events"]["status"], "ok", by["events"]["reason"])

    def test_skip_start_ignores_a_late_first_pose(self):
        by, _, _ = self.evaluate(runs=["late"])
        self.assertEqual(by["late"]["status"], "ok", by["late"]["reason"])
        by, _, _ = self.evaluate("--skip-start", "0", runs=["late"])
        self.assertEqual(by["late"]["status"], "fail")
        self.assertIn("poses for 92 % of the sequence (< 95 %)", by["late"]["reason"])

    def test_time_to_initialize_and_tables(self):
        by, rows, md = self.evaluate()
        self.assertEqual(by["off"]["time_to_initialize_s"], 1.5)
        self.assertEqual(by["never"]["time_to_initialize_s"], -1.0)
        self.assertEqual(rows["off"]["time_to_initialize_s"], "1.5")
        failures = md[md.index("**Failed runs / runs"):].split("\n\n**")[0]
        cells = {ln.split("|")[1].strip(): ln.split("|")[2].strip()
                 for ln in failures.splitlines() if ln.startswith("| ")}
        self.assertEqual(cells["off"], "0/1")
        self.assertEqual(cells["residual"], "1/1")
        self.assertEqual(cells["never"], "1/1")
        init = md[md.index("**Time to initialize [s]"):].split("\n\n**")[0]
        cells = {ln.split("|")[1].strip(): ln.split("|")[2].strip()
                 for ln in init.splitlines() if ln.startswith("| ")}
        self.assertEqual(cells["off"], "1.50")
        self.assertEqual(cells["never"], "never")

    def test_bad_options(self):
        with contextlib.redirect_stderr(io.StringIO()):
            for bad in (["--min-coverage", "1.5"], ["--skip-start", "-1"]):
                with self.assertRaises(SystemExit) as cm:
                    cli.main(["--out", self.tmp.name, *bad, self.runs["full"]])
                self.assertEqual(cm.exception.code, 2)


class GeomeanOverSequencesTest(unittest.TestCase):
    def test_failed_sequences_left_out_and_counted(self):
        inf = math.inf
        seqs = [[1.0, 1.0, 1.0], [4.0, 4.0], [2.0, inf, 2.0], [inf, inf, 1.0]]
        point, interval, n_ok, n_failed = repeats.geomean_over_sequences(seqs)
        self.assertAlmostEqual(point, 2.0)            # (1 x 4 x 2) ** (1/3)
        self.assertEqual((n_ok, n_failed), (3, 1))
        lo, hi = interval
        self.assertLessEqual(lo, point)
        self.assertGreaterEqual(hi, point)
        self.assertGreater(hi, lo)
        self.assertEqual(repeats.geomean_over_sequences(seqs)[1], interval)   # reproducible

    def test_all_failed_or_too_few(self):
        self.assertEqual(repeats.geomean_over_sequences([[math.inf], [math.inf]]),
                         (None, None, 0, 2))
        point, interval, _, _ = repeats.geomean_over_sequences([[1.0], [4.0]])
        self.assertAlmostEqual(point, 2.0)
        self.assertIsNone(interval)                   # two sequences: no interval

    def test_table(self):
        def rec(mode, seq, level, rmse, status="ok"):
            return {"mode": mode, "row": mode, "sequence": seq, "level": level,
                    "status": status, "summary": {},
                    "trajectory": {"ate": {"rmse": rmse}} if rmse is not None else None}
        records = [rec("off", "a", "high", 1.0), rec("off", "b", "high", 4.0),
                   rec("off", "c", "none", 2.0), rec("off", "d", "none", None, "fail")]
        table = cli.geomean_table(records)
        self.assertEqual(table.cells[("off", ("", "high"))], "2.000 (2 seq)")
        self.assertEqual(table.cells[("off", ("", "none"))], "2.000 (1 of 2 seq, 1 failed)")
        self.assertTrue(table.cells[("off", ("", cli.ALL_LEVELS))].startswith("2.000 ["))
        self.assertTrue(table.cells[("off", ("", cli.ALL_LEVELS))].endswith(
            "(3 of 4 seq, 1 failed)"))


if __name__ == "__main__":
    unittest.main()
