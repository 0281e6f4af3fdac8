"""ROC AUC, dynamicity maps against masks, weight separation."""

import os
import tempfile
import unittest

import numpy as np

import synthetic as S
from evaluation import masks as M
from evaluation.errors import InputError


class RocAucTest(unittest.TestCase):
    def setUp(self):
        self.rng = np.random.default_rng(3)
        self.labels = self.rng.random(20000) < 0.2

    def test_perfect_map(self):
        scores = self.labels.astype(float) * 0.5 + 0.25 + 0.1 * self.rng.random(self.labels.size)
        self.assertEqual(M.roc_auc(scores, self.labels), 1.0)

    def test_random_map(self):
        self.assertAlmostEqual(M.roc_auc(self.rng.random(self.labels.size), self.labels),
                               0.5, delta=0.02)

    def test_inverted_map(self):
        self.assertEqual(M.roc_auc(~self.labels * 1.0, self.labels), 0.0)

    def test_ties_count_half(self):
        self.assertEqual(M.roc_auc(np.zeros(10), np.arange(10) < 3), 0.5)
        # hand-computed: pos {0.8, 0.4}, neg {0.4, 0.1}: pairs 1, 1, 0.5, 1
        self.assertAlmostEqual(M.roc_auc([0.8, 0.4, 0.4, 0.1], [1, 1, 0, 0]), 3.5 / 4)

    def test_one_class_only_is_nan(self):
        self.assertTrue(np.isnan(M.roc_auc([0.1, 0.2], [1, 1])))

    def test_histogram_matches_ranks(self):
        levels = self.rng.integers(0, 300, size=5000)
        labels = self.rng.random(5000) < (levels / 300.0)
        h = M.LevelHistogram()
        h.add(levels, labels)
        self.assertAlmostEqual(h.auc(), M.roc_auc(levels, labels), places=12)
        fpr, tpr = h.roc_curve()
        self.assertEqual((fpr[0], tpr[0]), (0.0, 0.0))
        self.assertAlmostEqual(fpr[-1], 1.0)
        self.assertAlmostEqual(tpr[-1], 1.0)
        self.assertAlmostEqual(np.trapezoid(tpr, fpr) if hasattr(np, "trapezoid")
                               else np.trapz(tpr, fpr), h.auc(), places=3)


class MaskFilesTest(unittest.TestCase):
    """PNG folders: dynamicity/<ns>.png (16 bit) against masks/<ns>.png."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.rng = np.random.default_rng(5)
        self.mdir = os.path.join(self.tmp.name, "masks")
        self.ddir = os.path.join(self.tmp.name, "dyn")
        os.makedirs(self.mdir)
        os.makedirs(self.ddir)
        self.stamps = [1_000_000_000 + k * 50_000_000 for k in range(4)]
        self.masks = []
        for k, t in enumerate(self.stamps):
            m = np.zeros((30, 40), np.uint8)
            m[5 + k:15 + k, 10:20] = 255
            self.masks.append(m > 0)
            S.write_png8(os.path.join(self.mdir, f"{t}.png"), m)

    def write_maps(self, fn, offset_ns=0):
        for t, m in zip(self.stamps, self.masks):
            S.write_png16(os.path.join(self.ddir, f"{t + offset_ns}.png"), fn(m))

    def test_perfect_random_inverted(self):
        self.write_maps(lambda m: np.where(m, 60000, 1000))
        self.assertEqual(M.dynamicity_auc(self.ddir, self.mdir)["auc"], 1.0)
        self.write_maps(lambda m: self.rng.integers(0, 65536, m.shape))
        self.assertAlmostEqual(M.dynamicity_auc(self.ddir, self.mdir)["auc"], 0.5, delta=0.05)
        self.write_maps(lambda m: np.where(m, 0, 65535))
        res = M.dynamicity_auc(self.ddir, self.mdir)
        self.assertEqual(res["auc"], 0.0)
        self.assertEqual(res["n_frames"], 4)
        self.assertEqual(res["n_moving_px"], 4 * 100)

    def test_nearest_within_one_ms(self):
        self.write_maps(lambda m: np.where(m, 65535, 0), offset_ns=600_000)   # 0.6 ms late
        self.assertEqual(M.dynamicity_auc(self.ddir, self.mdir)["n_frames"], 4)
        for f in os.listdir(self.ddir):
            os.remove(os.path.join(self.ddir, f))
        self.write_maps(lambda m: np.where(m, 65535, 0), offset_ns=2_000_000)  # 2 ms late
        with self.assertRaises(InputError):
            M.dynamicity_auc(self.ddir, self.mdir)

    def test_16bit_png_levels_survive(self):
        path = os.path.join(self.tmp.name, "x.png")
        S.write_png16(path, np.array([[0, 1, 32768, 65535]]))
        np.testing.assert_array_equal(M.load_dynamicity_levels(path), [[0, 1, 32768, 65535]])

    def test_nearest(self):
        stamps = np.array([100, 200, 300], dtype=np.int64)
        self.assertEqual(M.nearest(stamps, 249, 60), 1)
        self.assertEqual(M.nearest(stamps, 251, 60), 2)
        self.assertEqual(M.nearest(stamps, 500, 60), -1)
        self.assertEqual(M.nearest(np.array([], dtype=np.int64), 5, 10), -1)


class WeightSeparationTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.mdir = os.path.join(self.tmp.name, "masks")
        os.makedirs(self.mdir)
        m = np.zeros((20, 30), np.uint8)
        m[0:10, 0:10] = 255                    # moving object top left
        S.write_png8(os.path.join(self.mdir, "2000000000.png"), m)
        S.write_png8(os.path.join(self.mdir, "2050000000.png"), np.zeros_like(m))

    def write_csv(self, text):
        path = os.path.join(self.tmp.name, "weights.csv")
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_hand_made_case(self):
        path = self.write_csv(
            "t,feature_id,u,v,dynamicity,weight\n"
            "2.0,1,2.0,3.0,0.9,0.10\n"        # moving
            "2.0,2,9.4,9.4,0.7,0.30\n"        # moving (rounds to 9,9)
            "2.0,3,5.0,5.0,0.8,0.20\n"        # moving
            "2.0,4,20.0,5.0,0.1,0.90\n"       # static
            "2.0,5,25.0,15.0,0.2,1.00\n"      # static
            "2.0,6,9.6,2.0,0.3,0.80\n"        # rounds to u=10: static
            "2.0500004,7,3.0,3.0,0.0,0.95\n"  # second frame (0.4 ms off): all static
            "2.0,8,40.0,5.0,0.5,0.50\n"       # outside the image
            "3.0,9,1.0,1.0,0.5,0.50\n")       # no mask at that time
        r = M.weight_separation(path, self.mdir)
        self.assertEqual((r["n_moving"], r["n_static"]), (3, 4))
        self.assertEqual(r["n_outside_image"], 1)
        self.assertEqual(r["n_unmatched"], 1)
        self.assertAlmostEqual(r["median_weight_moving"], 0.20)
        self.assertAlmostEqual(r["median_weight_static"], (0.90 + 0.95) / 2)
        self.assertAlmostEqual(r["median_dynamicity_moving"], 0.8)
        self.assertAlmostEqual(r["median_dynamicity_static"], (0.1 + 0.2) / 2)
        self.assertEqual(r["weight_auc"], 1.0)   # every moving weight below every static one

    def test_no_header_and_bad_line(self):
        ok = self.write_csv("2.0,1,2,3,0.9,0.1\n2.0,2,20,5,0.1,0.9\n")
        self.assertEqual(M.weight_separation(ok, self.mdir)["n_moving"], 1)
        bad = self.write_csv("t,feature_id,u,v,dynamicity,weight\n2.0,1,2,3,0.9,0.1\n2.0,2,x,5,0.1,0.9\n")
        with self.assertRaises(InputError) as cm:
            M.read_weights(bad)
        self.assertIn(f"{bad}:3:", str(cm.exception))


if __name__ == "__main__":
    unittest.main()
