"""End to end: tools/evaluate on a synthetic suite of runs."""

import contextlib
import csv
import io
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import synthetic as S
from evaluation import cli


def run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


def add_masks_and_maps(seq_dir, run_dir, stamps, quality):
    """Masks beside the runs; dynamicity maps and weights.csv in the run.
    quality: 'perfect' or 'inverted'."""
    mdir = os.path.join(seq_dir, "masks")
    ddir = os.path.join(run_dir, "dynamicity")
    os.makedirs(mdir, exist_ok=True)
    os.makedirs(ddir, exist_ok=True)
    rows = ["t,feature_id,u,v,dynamicity,weight"]
    for k, t in enumerate(stamps[:5]):
        ns = int(round(t * 1e9))
        m = np.zeros((24, 32), np.uint8)
        m[4:12, 4:12] = 255
        S.write_png8(os.path.join(mdir, f"{ns}.png"), m)
        d = np.where(m > 0, 60000, 2000) if quality == "perfect" else np.where(m > 0, 0, 65535)
        S.write_png16(os.path.join(ddir, f"{ns}.png"), d)
        rows.append(f"{t:.9f},{10 * k},6,6,0.9,0.2")    # on the object
        rows.append(f"{t:.9f},{10 * k + 1},20,20,0.1,0.95")  # static
    with open(os.path.join(run_dir, "weights.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")


class EvaluateCliTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        rng = np.random.default_rng(11)
        cls.gt = S.ground_truth(n=300)
        root = os.path.join(cls.tmp.name, "suite")
        cls.root = root
        for level in ("none", "high"):
            seq = os.path.join(root, f"ecmd_{level}_s1")
            S.write_gt(os.path.join(seq, "groundtruth.txt"), *cls.gt)
            S.make_run(seq, "off", rng, noise=0.05, gt=cls.gt)
            S.make_run(seq, "residual", rng, noise=0.02, gt=cls.gt,
                       drift=60.0 if level == "high" else 0.0)
            if level == "none":
                ev = S.make_run(seq, "events", rng, noise=0.0, gt=cls.gt,
                                summary={"mode": "events", "initialized": True})
                add_masks_and_maps(seq, ev, cls.gt[0], "perfect")
            else:
                # the runner never initialized: stub summary, no trajectory
                ev = os.path.join(seq, "events")
                os.makedirs(ev)
                with open(os.path.join(ev, "summary.json"), "w") as f:
                    json.dump({"mode": "events", "sequence": "ecmd_high_s1",
                               "initialized": False}, f)
        cls.out = os.path.join(cls.tmp.name, "eval")
        cls.rc, cls.stdout, cls.stderr = run_cli(["--out", cls.out, root])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_code_and_stdout(self):
        self.assertEqual(self.rc, 0, self.stderr)
        self.assertIn("| mode", self.stdout)
        self.assertIn("SE(3)", self.stdout)

    def test_table_csv_rows_and_columns(self):
        with open(os.path.join(self.out, "table.csv")) as f:
            grid = list(csv.reader(f))
        self.assertEqual(grid[0], ["mode", "ecmd_s1 none", "ecmd_s1 high"])
        self.assertEqual([r[0] for r in grid[1:]], ["off", "residual", "events"])
        cells = {r[0]: r[1:] for r in grid[1:]}
        self.assertAlmostEqual(float(cells["off"][0]), 0.05 * np.sqrt(3), delta=0.015)
        self.assertAlmostEqual(float(cells["residual"][0]), 0.02 * np.sqrt(3), delta=0.008)
        self.assertEqual(cells["residual"][1], "fail")     # big drift
        self.assertLess(float(cells["events"][0]), 1e-6)
        self.assertEqual(cells["events"][1], "fail")       # not initialized

    def test_table_md(self):
        with open(os.path.join(self.out, "table.md")) as f:
            md = f.read()
        header = next(ln for ln in md.splitlines() if ln.startswith("| mode"))
        self.assertEqual([c.strip() for c in header.strip("|").split("|")],
                         ["mode", "ecmd_s1 none", "ecmd_s1 high"])
        for row in ("| off", "| residual", "| events"):
            self.assertIn(row, md)
        self.assertIn("ROC AUC", md)
        self.assertIn("not initialized", md)

    def test_ratio_to_mode_off(self):
        with open(os.path.join(self.out, "table.md")) as f:
            md = f.read()
        block = md[md.index("ATE RMSE / mode off"):]
        block = block[:block.index("\n\n**") if "\n\n**" in block else len(block)]
        rows = {ln.split("|")[1].strip(): [c.strip() for c in ln.strip("|").split("|")[1:]]
                for ln in block.splitlines() if ln.startswith("| ") and not ln.startswith("| mode")}
        self.assertEqual(sorted(rows), ["events", "residual"])   # no row for off itself
        self.assertAlmostEqual(float(rows["residual"][0]), 0.4, delta=0.2)
        self.assertEqual(rows["residual"][1], "fail")
        self.assertEqual(float(rows["events"][0]), 0.0)
        self.assertEqual(rows["events"][1], "fail")

    def test_results_json(self):
        with open(os.path.join(self.out, "results.json")) as f:
            res = json.load(f)
        self.assertEqual(res["alignment"]["method"], "se3")
        self.assertFalse(res["alignment"]["correct_scale"])
        self.assertEqual(len(res["runs"]), 6)
        by = {(r["mode"], r["level"]): r for r in res["runs"]}
        self.assertEqual(by[("residual", "high")]["status"], "fail")
        self.assertIn("path length", by[("residual", "high")]["reason"])
        self.assertEqual(by[("events", "high")]["status"], "fail")
        ev = by[("events", "none")]
        self.assertEqual(ev["status"], "ok")
        self.assertEqual(ev["masks"]["dynamicity"]["auc"], 1.0)
        w = ev["masks"]["weights"]
        self.assertAlmostEqual(w["median_weight_moving"], 0.2)
        self.assertAlmostEqual(w["median_weight_static"], 0.95)
        self.assertIsNone(by[("off", "none")]["masks"])   # no maps / weights in that run
        self.assertGreater(by[("off", "none")]["trajectory"]["path_length"], 50)

    def test_plots_written(self):
        plots = os.listdir(os.path.join(self.out, "plots"))
        for name in ("ate_by_level.png", "roc.png", "ecmd_s1_none_off_trajectory.png",
                     "ecmd_s1_none_off_ate.png"):
            self.assertIn(name, plots)

    def test_runs_csv(self):
        with open(os.path.join(self.out, "runs.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 6)
        self.assertEqual({r["status"] for r in rows}, {"ok", "fail"})


class EvaluateCliErrorsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.rng = np.random.default_rng(2)
        self.gt = S.ground_truth(n=100)
        self.seq = os.path.join(self.tmp.name, "viode_low_s4")
        self.out = os.path.join(self.tmp.name, "eval")

    def test_missing_trajectory_is_fail_not_crash(self):
        S.write_gt(os.path.join(self.seq, "groundtruth.txt"), *self.gt)
        S.make_run(self.seq, "off", self.rng, noise=0.01, gt=self.gt)
        os.makedirs(os.path.join(self.seq, "events"))
        rc, out, err = run_cli(["--out", self.out, os.path.join(self.seq, "off"),
                                os.path.join(self.seq, "events")])
        self.assertEqual(rc, 0)
        self.assertIn("trajectory_tum.txt: trajectory file not found", err)
        with open(os.path.join(self.out, "table.csv")) as f:
            grid = list(csv.reader(f))
        self.assertEqual(grid[0], ["mode", "viode_s4 low"])
        self.assertEqual(dict((r[0], r[1]) for r in grid[1:])["events"], "fail")

    def test_bad_line_reported_and_others_continue(self):
        S.write_gt(os.path.join(self.seq, "groundtruth.txt"), *self.gt)
        S.make_run(self.seq, "off", self.rng, gt=self.gt)
        bad = S.make_run(self.seq, "residual", self.rng, gt=self.gt)
        with open(os.path.join(bad, "trajectory_tum.txt"), "a") as f:
            f.write("123.0 1 2 3 oops\n")
        rc, out, err = run_cli(["--out", self.out, self.seq])
        self.assertEqual(rc, 0)
        self.assertIn(os.path.join(bad, "trajectory_tum.txt") + ":101:", err)
        self.assertRegex(out, r"\| residual +\| fail")
        self.assertRegex(out, r"\| off +\| 0\.000")

    def test_no_ground_truth(self):
        run = S.make_run(self.seq, "off", self.rng, gt=self.gt)
        rc, out, err = run_cli(["--out", self.out, run])
        self.assertEqual(rc, 1)
        self.assertIn("no ground truth found", err)
        self.assertIn("nothing could be evaluated", err)
        self.assertIn("n/a", out)

    def test_explicit_gt_and_sim3(self):
        gt = os.path.join(self.tmp.name, "gt.txt")
        S.write_gt(gt, *self.gt)
        run = S.make_run(self.seq, "events", self.rng, gt=self.gt)
        rc, out, err = run_cli(["--out", self.out, "--gt", gt, "--align", "sim3",
                                "--no-plots", run])
        self.assertEqual(rc, 0, err)
        with open(os.path.join(self.out, "results.json")) as f:
            res = json.load(f)
        self.assertEqual(res["alignment"]["method"], "sim3")
        self.assertTrue(res["alignment"]["correct_scale"])
        self.assertFalse(os.path.exists(os.path.join(self.out, "plots")))

    def test_missing_gt_file_argument(self):
        run = S.make_run(self.seq, "off", self.rng, gt=self.gt)
        rc, _out, err = run_cli(["--out", self.out, "--gt", "/nonexistent/gt.txt", run])
        self.assertEqual(rc, 1)
        self.assertIn("/nonexistent/gt.txt: ground-truth file not found", err)

    def test_two_runs_in_one_cell_get_distinct_rows(self):
        S.write_gt(os.path.join(self.seq, "groundtruth.txt"), *self.gt)
        a = S.make_run(self.seq, "a", self.rng, gt=self.gt, summary={"mode": "off"})
        b = S.make_run(self.seq, "b", self.rng, gt=self.gt, summary={"mode": "off"})
        rc, out, _err = run_cli(["--out", self.out, "--no-plots", a, b])
        self.assertEqual(rc, 0)
        self.assertIn(f"off [{a}]", out)
        self.assertIn(f"off [{b}]", out)


class WrapperTest(unittest.TestCase):
    def test_help_through_wrapper(self):
        tool = os.path.join(S.REPO, "tools", "evaluate")
        self.assertTrue(os.access(tool, os.X_OK))
        p = subprocess.run([tool, "--help"], capture_output=True, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("--masks", p.stdout)
        self.assertIn("example:", p.stdout)

    def test_usage_error(self):
        tool = os.path.join(S.REPO, "tools", "evaluate")
        p = subprocess.run([tool, "--align", "bogus", "--out", "/tmp/x", "r"],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(p.returncode, 2)


if __name__ == "__main__":
    unittest.main()
