"""tools/run_suite with a stand-in for the offline runner."""

import json
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

import numpy as np

import synthetic as S

RUN_SUITE = os.path.join(S.REPO, "tools", "run_suite")

# Stand-in for e2vins_offline: copies <seq>/fake_<mode>.txt (with --start S:
# fake_<mode>_<S>.txt) to the trajectory, writes a summary, and fails (exit 3,
# nothing written) for mode "events" and for mode residual started at 0.1 s.
FAKE_RUNNER = textwrap.dedent("""\
    #!{python}
    import json, os, shutil, sys
    a = sys.argv[1:]
    opt = {{a[i]: a[i + 1] for i in range(0, len(a) - 1) if a[i].startswith("--")
           and not a[i + 1].startswith("--")}}
    assert "--deterministic" in a, "missing --deterministic"
    seq = os.path.dirname(os.path.dirname(opt["--config"]))
    assert os.path.isfile(opt["--bag"])
    mode, out = opt["--mode"], opt["--out"]
    start = opt.get("--start")
    os.makedirs(out, exist_ok=True)
    print("fake runner", mode)
    if mode == "events" or (mode == "residual" and start == "0.1"):
        print("boom: estimator diverged", file=sys.stderr)
        sys.exit(3)
    shutil.copy(os.path.join(seq, "fake_" + mode + ("_" + start if start else "") + ".txt"),
                os.path.join(out, "trajectory_tum.txt"))
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump({{"mode": mode, "initialized": True, "resets": 0,
                   "start_s": float(start or 0)}}, f)
""")


class RunSuiteTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.runner = os.path.join(self.tmp.name, "fake_offline")
        with open(self.runner, "w") as f:
            f.write(FAKE_RUNNER.format(python=sys.executable))
        os.chmod(self.runner, 0o755)
        rng = np.random.default_rng(4)
        gt = S.ground_truth(n=120)
        self.seqs = []
        for level in ("none", "mid"):
            seq = os.path.join(self.tmp.name, "data", f"ecmd_{level}_s1")
            os.makedirs(os.path.join(seq, "config"))
            open(os.path.join(seq, "config", "e2vins.yaml"), "w").close()
            open(os.path.join(seq, "sequence.bag"), "w").close()
            S.write_gt(os.path.join(seq, "groundtruth.txt"), *gt)
            os.makedirs(os.path.join(seq, "masks"))
            # repeats (--start 0.05, 0.1) of increasing error
            for mode in ("off", "residual"):
                for suffix, noise in (("", 0.01), ("_0.05", 0.04), ("_0.1", 0.2)):
                    tmp_run = S.make_run(self.tmp.name, "scratch", rng, noise=noise, gt=gt)
                    os.replace(os.path.join(tmp_run, "trajectory_tum.txt"),
                               os.path.join(seq, f"fake_{mode}{suffix}.txt"))
            self.seqs.append(seq)
        self.out = os.path.join(self.tmp.name, "results")

    def suite(self, *extra):
        return subprocess.run([RUN_SUITE, "--sequences", *self.seqs, "--out", self.out,
                               "--offline", self.runner, *extra],
                              capture_output=True, text=True, timeout=300)

    def test_runs_all_and_evaluates(self):
        p = self.suite("--modes", "off,residual,events", "--jobs", "2", "--evaluate")
        self.assertEqual(p.returncode, 1, p.stderr)   # the events runs failed
        self.assertIn("4/6 run(s) ok", p.stderr)
        self.assertIn("6/6", p.stderr)                # progress reached the end
        self.assertIn("ETA", p.stderr)
        seq_out = os.path.join(self.out, "ecmd_none_s1")
        self.assertTrue(os.path.isfile(os.path.join(seq_out, "groundtruth.txt")))
        self.assertTrue(os.path.isdir(os.path.join(seq_out, "masks")))
        with open(os.path.join(seq_out, "events", "summary.json")) as f:
            stub = json.load(f)
        self.assertFalse(stub["initialized"])
        self.assertEqual(stub["runner_exit_code"], 3)
        self.assertIn("boom", stub["runner_error"])
        with open(os.path.join(seq_out, "events", "runner.log")) as f:
            self.assertIn("--deterministic", f.read())
        # the evaluation ran and shows the failed mode as "fail"
        with open(os.path.join(self.out, "eval", "table.csv")) as f:
            lines = f.read().splitlines()
        self.assertEqual(lines[0], "mode,ecmd_s1 none,ecmd_s1 mid")
        self.assertEqual(lines[3], "events,fail,fail")
        self.assertTrue(lines[1].startswith("off,0.0"))

    def test_prints_evaluate_command(self):
        p = self.suite("--modes", "off")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("evaluate with:", p.stdout)
        self.assertIn(os.path.join("tools", "evaluate"), p.stdout)
        self.assertTrue(os.path.isfile(
            os.path.join(self.out, "ecmd_mid_s1", "off", "trajectory_tum.txt")))

    def test_repeats_share_a_cell_with_median_and_failures(self):
        p = subprocess.run([RUN_SUITE, "--sequences", self.seqs[0], "--out", self.out,
                            "--offline", self.runner, "--modes", "off,residual",
                            "--repeats", "3", "--evaluate"],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 1, p.stderr)   # residual_r2 failed
        self.assertIn("x 3 repeats", p.stderr)
        self.assertIn("5/6 run(s) ok; failed: ecmd_none_s1/residual_r2", p.stderr)
        seq_out = os.path.join(self.out, "ecmd_none_s1")
        with open(os.path.join(seq_out, "off_r2", "runner.log")) as f:
            self.assertIn("--start 0.1", f.read())
        with open(os.path.join(seq_out, "residual_r2", "summary.json")) as f:
            self.assertEqual(json.load(f)["start_s"], 0.1)   # the stub keeps its place
        import csv
        with open(os.path.join(self.out, "eval", "runs.csv")) as f:
            runs = list(csv.DictReader(f))
        self.assertEqual(len(runs), 6)
        off = sorted(float(r["ate_rmse"]) for r in runs if r["mode"] == "off")
        res = sorted(float(r["ate_rmse"]) for r in runs
                     if r["mode"] == "residual" and r["status"] == "ok")
        self.assertEqual(sorted({r["start_s"] for r in runs}), ["0", "0.05", "0.1"])
        with open(os.path.join(self.out, "eval", "table.csv")) as f:
            rows = {ln.split(",", 1)[0]: ln.split(",", 1)[1] for ln in f.read().splitlines()}
        self.assertEqual(rows["off"], f'"{off[1]:.3f} ({off[0]:.3f}-{off[2]:.3f}, 3 runs)"')
        # the failure counts as the worst run: the median is the larger success
        self.assertEqual(rows["residual"],
                         f'"{res[1]:.3f} ({res[0]:.3f}-{res[1]:.3f}, 3 runs, 1 fail)"')
        with open(os.path.join(self.out, "eval", "table.md")) as f:
            md = f.read()
        ratio = md[md.index("ATE RMSE / mode off"):].splitlines()
        cell = next(ln for ln in ratio if ln.startswith("| residual")).split("|")[2].strip()
        self.assertAlmostEqual(float(cell.split()[0]), res[1] / off[1], delta=0.006)
        self.assertRegex(cell, r"^\S+ \[\S+-\S+\]$")   # 3 repeats each: an interval

    def test_missing_runner_is_a_clear_error(self):
        p = subprocess.run([RUN_SUITE, "--sequences", *self.seqs, "--out", self.out,
                            "--offline", os.path.join(self.tmp.name, "nope")],
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 2)
        self.assertIn("offline runner not found", p.stderr)
        self.assertFalse(os.path.exists(self.out))

    def test_bad_sequence_and_mode(self):
        p = subprocess.run([RUN_SUITE, "--sequences", self.tmp.name, "--out", self.out,
                            "--offline", self.runner], capture_output=True, text=True,
                           timeout=60)
        self.assertEqual(p.returncode, 2)
        self.assertIn("sequence.bag: not found", p.stderr)
        p = self.suite("--modes", "off,fancy")
        self.assertEqual(p.returncode, 2)
        self.assertIn("unknown mode(s) fancy", p.stderr)

    def test_dry_run(self):
        p = self.suite("--modes", "events", "--dry-run", "--dump-dynamicity")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.count("--mode events --deterministic --dump-dynamicity"), 2)
        self.assertFalse(os.path.exists(self.out))


if __name__ == "__main__":
    unittest.main()
