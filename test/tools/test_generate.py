"""tools/run_suite --generate / --heldout / --tuning with stand-ins for the
simulator and the offline runner; sequence folder names as tools/evaluate
reads them."""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
import unittest

import numpy as np

import synthetic as S
import test_run_suite
from evaluation import run_suite
from evaluation.runs import describe_run, parse_name

RUN_SUITE = os.path.join(S.REPO, "tools", "run_suite")

# Stand-in for tools/e2vins_sim: copies the files of TEMPLATE into --out,
# writes meta.json, logs its call to CALLS; fails (exit 1, no bag) with
# FAKE_SIM_FAIL set.
FAKE_SIM = textwrap.dedent("""\
    #!{python}
    import json, os, shutil, sys
    a = sys.argv[1:]
    opt = {{a[i]: a[i + 1] for i in range(0, len(a) - 1, 2)}}
    out = opt["--out"]
    with open({calls!r}, "a") as f:
        f.write(" ".join(a) + "\\n")
    print("e2vins_sim: frame 1/100", file=sys.stderr)
    os.makedirs(os.path.join(out, "config"), exist_ok=True)
    if os.environ.get("FAKE_SIM_FAIL"):
        open(os.path.join(out, "sequence.bag"), "w").close()
        print("e2vins_sim: error: out of disk", file=sys.stderr)
        sys.exit(1)
    for name in os.listdir({template!r}):
        shutil.copy(os.path.join({template!r}, name), os.path.join(out, name))
    open(os.path.join(out, "sequence.bag"), "w").close()
    open(os.path.join(out, "config", "e2vins.yaml"), "w").close()
    with open(os.path.join(out, "meta.json"), "w") as f:
        json.dump({{"layout": opt["--layout"], "level": opt["--level"],
                   "seed": int(opt["--seed"]), "scenario": opt["--scenario"]}}, f)
""")


class SeedsTest(unittest.TestCase):
    def test_lists_and_ranges(self):
        self.assertEqual(run_suite.parse_seeds("1000-1004"), [1000, 1001, 1002, 1003, 1004])
        self.assertEqual(run_suite.parse_seeds("3,7,10-12"), [3, 7, 10, 11, 12])
        self.assertEqual(run_suite.parse_seeds(" 5, 5,4-6 "), [5, 4, 6])
        self.assertEqual(run_suite.parse_seeds("999"), [999])

    def test_bad_seeds(self):
        for bad in ("1004-1000", "abc", "", "1000-", "-3", "1.5"):
            with self.assertRaises(ValueError, msg=bad):
                run_suite.parse_seeds(bad)

    def test_split(self):
        seeds = [(n, f"seed {n}") for n in (999, 1000)]
        held = run_suite.split_problems(seeds, heldout=True)
        self.assertEqual(len(held), 1)
        self.assertIn("seed 999 is a tuning seed", held[0])
        tune = run_suite.split_problems(seeds, tuning=True)
        self.assertEqual(len(tune), 1)
        self.assertIn("seed 1000 is held out", tune[0])
        self.assertEqual(run_suite.split_problems(seeds), [])
        self.assertIn("seed unknown", run_suite.split_problems([(None, "x")], heldout=True)[0])


class FolderNameTest(unittest.TestCase):
    def test_round_trip(self):
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        for layout in run_suite.SIM_LAYOUTS:
            for scenario in run_suite.SIM_SCENARIOS:
                for level in run_suite.SIM_LEVELS:
                    for seed in (0, 999, 1000, 1004):
                        name = run_suite.sequence_folder_name(layout, scenario, level, seed)
                        self.assertEqual(name, f"{layout}_{scenario}_{level}_s{seed}")
                        p = parse_name(name)
                        got = (p["sequence"], p["level"], p["layout"], p["scenario"], p["seed"])
                        want = (f"{layout}_{scenario}_s{seed}", level, layout, scenario, seed)
                        self.assertEqual(got, want, name)
                        # a run below the folder, and a run whose summary names it
                        run = os.path.join(tmp.name, name, "events")
                        os.makedirs(run, exist_ok=True)
                        info = describe_run(run)
                        self.assertEqual((info.mode, info.column, info.scenario, info.seed),
                                         ("events", want[:2], scenario, seed))
                        other = os.path.join(tmp.name, "elsewhere", "run")
                        os.makedirs(other, exist_ok=True)
                        with open(os.path.join(other, "summary.json"), "w") as f:
                            json.dump({"mode": "off", "sequence": name, "level": level}, f)
                        info = describe_run(other)
                        self.assertEqual(info.column, want[:2])
                        self.assertEqual(run_suite.sequence_seed(os.path.join(tmp.name, name)),
                                         seed)

    def test_old_names_unchanged(self):
        p = parse_name("ecmd_high_s3")
        self.assertEqual((p["sequence"], p["scenario"]), ("ecmd_s3", ""))
        p = parse_name("Dense_street_day_easy_a")
        self.assertEqual((p["sequence"], p["scenario"]), ("Dense_street_day_easy_a", ""))


class GenerateTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        d = self.tmp.name
        self.runner = os.path.join(d, "fake_offline")
        with open(self.runner, "w") as f:
            f.write(test_run_suite.FAKE_RUNNER.format(python=sys.executable))
        template = os.path.join(d, "template")
        rng = np.random.default_rng(3)
        gt = S.ground_truth(n=200)     # 10 s
        S.write_gt(os.path.join(template, "groundtruth.txt"), *gt)
        run = S.make_run(d, "scratch", rng, noise=0.01, gt=gt)
        shutil.move(os.path.join(run, "trajectory_tum.txt"), os.path.join(template, "fake_off.txt"))
        self.calls = os.path.join(d, "sim_calls.txt")
        self.sim = os.path.join(d, "fake_sim")
        with open(self.sim, "w") as f:
            f.write(FAKE_SIM.format(python=sys.executable, calls=self.calls, template=template))
        for p in (self.runner, self.sim):
            os.chmod(p, 0o755)
        self.out = os.path.join(d, "results")

    def suite(self, *args, env=None):
        return subprocess.run([RUN_SUITE, "--out", self.out, "--offline", self.runner,
                               "--sim", self.sim, "--modes", "off", *args],
                              capture_output=True, text=True, timeout=300,
                              env=dict(os.environ, **(env or {})))

    def sim_calls(self):
        if not os.path.isfile(self.calls):
            return []
        with open(self.calls) as f:
            return f.read().splitlines()

    def test_heldout_generates_runs_and_evaluates(self):
        args = ("--heldout", "--levels", "none,high", "--scenarios", "junction_stop",
                "--seeds", "1000-1001", "--duration", "10")
        p = self.suite(*args, "--evaluate")
        self.assertEqual(p.returncode, 0, p.stderr)
        calls = self.sim_calls()
        self.assertEqual(len(calls), 4)
        self.assertIn("--layout ecmd --level high --seed 1001 --duration 10 "
                      "--scenario junction_stop --out "
                      + os.path.join(self.out, "data", "ecmd_junction_stop_high_s1001"), calls)
        self.assertIn("sequence 4/4 ecmd_junction_stop_high_s1001: generated", p.stderr)
        with open(os.path.join(self.out, "data", "ecmd_junction_stop_none_s1000",
                               "sim.log")) as f:
            self.assertIn("frame 1/100", f.read())
        with open(os.path.join(self.out, "eval", "table.csv")) as f:
            header = f.readline().strip().split(",")
        self.assertEqual(header, ["mode", "ecmd_junction_stop_s1000 none",
                                  "ecmd_junction_stop_s1000 high",
                                  "ecmd_junction_stop_s1001 none",
                                  "ecmd_junction_stop_s1001 high"])
        self.assertIn("geometric mean over sequences", p.stdout)
        # again: the sequences exist and are not made again
        p = self.suite(*args)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(len(self.sim_calls()), 4)
        self.assertIn("4 of 4 sequence(s) exist, kept", p.stderr)

    def test_heldout_refuses_seed_999(self):
        p = self.suite("--heldout", "--seeds", "999-1001", "--levels", "none")
        self.assertEqual(p.returncode, 2)
        self.assertIn("seed 999 is a tuning seed", p.stderr)
        self.assertNotIn("seed 1000 is", p.stderr)
        self.assertEqual(self.sim_calls(), [])
        self.assertFalse(os.path.exists(self.out))

    def test_tuning_refuses_heldout_seeds(self):
        p = self.suite("--tuning", "--seeds", "998-1000", "--levels", "none")
        self.assertEqual(p.returncode, 2)
        self.assertIn("seed 1000 is held out", p.stderr)
        self.assertEqual(self.sim_calls(), [])

    def test_heldout_checks_given_sequences(self):
        seq = os.path.join(self.tmp.name, "data", "ecmd_high_s999")
        os.makedirs(os.path.join(seq, "config"))
        open(os.path.join(seq, "config", "e2vins.yaml"), "w").close()
        open(os.path.join(seq, "sequence.bag"), "w").close()
        p = self.suite("--heldout", "--sequences", seq)
        self.assertEqual(p.returncode, 2)
        self.assertIn("seed 999 is a tuning seed", p.stderr)
        p = self.suite("--tuning", "--sequences", seq, "--dry-run")
        self.assertEqual(p.returncode, 0, p.stderr)

    def test_options_need_each_other(self):
        p = self.suite("--generate")
        self.assertEqual(p.returncode, 2)
        self.assertIn("--generate needs --seeds", p.stderr)
        p = self.suite("--seeds", "1000")
        self.assertEqual(p.returncode, 2)
        self.assertIn("--seeds needs --generate", p.stderr)
        p = self.suite("--generate", "--seeds", "1", "--scenarios", "highway")
        self.assertEqual(p.returncode, 2)
        self.assertIn("unknown value(s) highway", p.stderr)
        p = self.suite()
        self.assertEqual(p.returncode, 2)
        self.assertIn("give --sequences", p.stderr)

    def test_failed_generation_runs_nothing(self):
        p = self.suite("--generate", "--seeds", "5", "--levels", "none",
                       env={"FAKE_SIM_FAIL": "1"})
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn("ecmd_street_none_s5: FAILED (exit code 1: e2vins_sim: error: out of disk",
                      p.stderr)
        seq = os.path.join(self.out, "data", "ecmd_street_none_s5")
        self.assertFalse(os.path.exists(os.path.join(seq, "sequence.bag")))   # made again next time
        self.assertFalse(os.path.exists(os.path.join(self.out, "ecmd_street_none_s5")))

    def test_dry_run_prints_the_simulator_commands(self):
        p = self.suite("--generate", "--seeds", "1,2", "--levels", "mid", "--layouts", "viode",
                       "--data", os.path.join(self.tmp.name, "seqs"), "--dry-run")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("--layout viode --level mid --seed 2 --duration 30 --scenario street --out "
                      + os.path.join(self.tmp.name, "seqs", "viode_street_mid_s2"), p.stdout)
        self.assertEqual(p.stdout.count("--mode off --deterministic"), 2)
        self.assertEqual(self.sim_calls(), [])
        self.assertFalse(os.path.exists(self.out))


if __name__ == "__main__":
    unittest.main()
