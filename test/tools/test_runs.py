"""Run labels from summary.json and folder names; ground truth lookup."""

import json
import os
import tempfile
import unittest

import synthetic  # noqa: F401
from evaluation.runs import describe_run, expand_run_args, parse_name


class ParseNameTest(unittest.TestCase):
    def test_simulator_name(self):
        p = parse_name("ecmd_high_s3")
        self.assertEqual((p["sequence"], p["level"], p["layout"], p["seed"]),
                         ("ecmd_s3", "high", "ecmd", 3))

    def test_viode_name(self):
        p = parse_name("city_day_3_high")
        self.assertEqual((p["sequence"], p["level"]), ("city_day", "high"))

    def test_flat_name_with_mode(self):
        p = parse_name("viode_mid_s1_events")
        self.assertEqual((p["sequence"], p["level"], p["mode"]), ("viode_s1", "mid", "events"))

    def test_scenario_names(self):
        for scenario in ("junction_stop", "stop_and_go"):
            p = parse_name("ecmd_%s_high_s1000_off" % scenario)
            self.assertEqual((p["sequence"], p["level"], p["scenario"], p["seed"], p["mode"]),
                             ("ecmd_%s_s1000" % scenario, "high", scenario, 1000, "off"))

    def test_no_level(self):
        p = parse_name("Dense_street_day_easy_a")
        self.assertEqual((p["sequence"], p["level"]), ("Dense_street_day_easy_a", ""))


class DescribeRunTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def mkrun(self, rel, summary=None):
        path = os.path.join(self.tmp.name, rel)
        os.makedirs(path, exist_ok=True)
        with open(os.path.join(path, "trajectory_tum.txt"), "w") as f:
            f.write("")
        if summary is not None:
            with open(os.path.join(path, "summary.json"), "w") as f:
                f.write(summary if isinstance(summary, str) else json.dumps(summary))
        return path

    def test_from_folder_names_and_gt_beside(self):
        run = self.mkrun("ecmd_mid_s2/residual")
        gt = os.path.join(self.tmp.name, "ecmd_mid_s2", "groundtruth.txt")
        open(gt, "w").close()
        info = describe_run(run)
        self.assertEqual((info.mode, info.sequence, info.level), ("residual", "ecmd_s2", "mid"))
        self.assertEqual(info.gt_path, gt)
        self.assertEqual(info.masks_dir, "")

    def test_summary_wins(self):
        run = self.mkrun("whatever/run1", {"mode": "events", "sequence": "city_day",
                                           "level": "low", "layout": "viode"})
        open(os.path.join(run, "groundtruth.txt"), "w").close()
        os.makedirs(os.path.join(run, "masks"))
        info = describe_run(run)
        self.assertEqual((info.mode, info.sequence, info.level, info.layout),
                         ("events", "city_day", "low", "viode"))
        self.assertEqual(info.gt_path, os.path.join(run, "groundtruth.txt"))
        self.assertEqual(info.masks_dir, os.path.join(run, "masks"))

    def test_summary_sequence_with_level_token(self):
        run = self.mkrun("x/off", {"sequence": "ecmd_high_s1"})
        info = describe_run(run)
        self.assertEqual((info.mode, info.sequence, info.level), ("off", "ecmd_s1", "high"))

    def test_broken_summary_is_a_note(self):
        run = self.mkrun("ecmd_low_s1/events", "{not json")
        info = describe_run(run)
        self.assertEqual(info.mode, "events")
        self.assertEqual(len(info.notes), 1)
        self.assertIn("summary.json:1:", info.notes[0])

    def test_expand_suite_folder(self):
        a = self.mkrun("out/ecmd_none_s1/off")
        b = self.mkrun("out/ecmd_none_s1/events")
        os.makedirs(os.path.join(self.tmp.name, "out", "ecmd_none_s1", "masks"))
        found = expand_run_args([os.path.join(self.tmp.name, "out")])
        self.assertEqual(sorted(found), sorted([a, b]))
        # a run folder given directly is kept, a missing one too
        missing = os.path.join(self.tmp.name, "missing")
        self.assertEqual(expand_run_args([a, missing]), [a, missing])


if __name__ == "__main__":
    unittest.main()
