"""ATE / RPE / alignment / failure rule on synthetic trajectories."""

import unittest

import numpy as np

import synthetic as S
from evaluation.metrics import evaluate_trajectory, posyaw_alignment
from evaluation.tum_io import Tum


def tum(stamps, xyz, rots):
    return Tum(np.asarray(stamps, float), np.asarray(xyz, float), S.quats(rots), "mem")


class MetricsTest(unittest.TestCase):
    def setUp(self):
        self.rng = np.random.default_rng(7)
        self.stamps, self.xyz, self.rots = S.ground_truth(n=500)
        self.gt = tum(self.stamps, self.xyz, self.rots)

    def run_of(self, noise=0.0, drift=0.0, scale=1.0, yaw_only=False, n=None):
        xyz = self.xyz.copy()
        if noise:
            xyz = xyz + self.rng.normal(scale=noise, size=xyz.shape)
        if drift:
            xyz = xyz + np.linspace(0, 1, len(xyz))[:, None] * np.array([drift, drift, 0])
        r, t = S.random_se3(self.rng, yaw_only=yaw_only)
        exyz, erots = S.transformed(xyz, self.rots, r, t, scale)
        k = n or len(xyz)
        return tum(self.stamps[:k], exyz[:k], erots[:k])

    def test_zero_noise_gives_zero_ate_after_se3_alignment(self):
        res = evaluate_trajectory(self.run_of(), self.gt, "se3")
        self.assertTrue(res.ok, res.reason)
        self.assertLess(res.ate_rmse, 1e-6)
        self.assertLess(res.rpe_trans_rmse, 1e-6)
        self.assertEqual(res.n_matched, 500)
        self.assertAlmostEqual(res.alignment["scale"], 1.0)

    def test_ate_matches_noise_level(self):
        sigma = 0.05
        res = evaluate_trajectory(self.run_of(noise=sigma), self.gt, "se3")
        self.assertTrue(res.ok, res.reason)
        expected = sigma * np.sqrt(3.0)   # 3-D RMSE of isotropic noise
        self.assertAlmostEqual(res.ate_rmse, expected, delta=0.1 * expected)
        self.assertGreater(res.path_length, 100.0)
        self.assertAlmostEqual(res.ate_percent, 100 * res.ate_rmse / res.path_length)

    def test_sim3_recovers_scale(self):
        run = self.run_of(scale=2.5)
        res_se3 = evaluate_trajectory(run, self.gt, "se3")
        res_sim3 = evaluate_trajectory(run, self.gt, "sim3")
        self.assertGreater(res_se3.ate_rmse, 1.0)
        self.assertLess(res_sim3.ate_rmse, 1e-6)
        self.assertAlmostEqual(res_sim3.alignment["scale"], 1 / 2.5, places=6)

    def test_scale_error_is_reported_whatever_the_alignment(self):
        for method in ("se3", "sim3", "posyaw"):
            too_long = evaluate_trajectory(self.run_of(scale=1.02), self.gt, method)
            self.assertAlmostEqual(too_long.scale_error_percent, 2.0, places=6, msg=method)
            too_short = evaluate_trajectory(self.run_of(scale=0.99), self.gt, method)
            self.assertAlmostEqual(too_short.scale_error_percent, -1.0, places=6, msg=method)
        self.assertAlmostEqual(evaluate_trajectory(self.run_of(), self.gt).scale_error_percent, 0.0, places=6)

    def test_posyaw_alignment(self):
        res = evaluate_trajectory(self.run_of(yaw_only=True), self.gt, "posyaw")
        self.assertLess(res.ate_rmse, 1e-6)
        # a tilted world frame is not undone by a yaw-only alignment
        res = evaluate_trajectory(self.run_of(), self.gt, "posyaw")
        self.assertGreater(res.ate_rmse, 0.1)

    def test_posyaw_closed_form(self):
        src = self.rng.normal(size=(50, 3))
        r = S.rot_z(0.7)
        dst = src @ r.T + np.array([1.0, -2.0, 3.0])
        rot, t = posyaw_alignment(src, dst)
        np.testing.assert_allclose(rot, r, atol=1e-12)
        np.testing.assert_allclose(t, [1, -2, 3], atol=1e-12)

    def test_big_drift_fails(self):
        res = evaluate_trajectory(self.run_of(drift=80.0), self.gt, "se3")
        self.assertFalse(res.ok)
        self.assertIn("% of path length", res.reason)
        self.assertGreater(res.ate_rmse, 0.1 * res.path_length)

    def test_fail_ratio_is_a_parameter(self):
        run = self.run_of(drift=80.0)
        self.assertTrue(evaluate_trajectory(run, self.gt, "se3", fail_ratio=10.0).ok)

    def test_too_short_fails(self):
        res = evaluate_trajectory(self.run_of(n=5), self.gt)
        self.assertFalse(res.ok)
        self.assertIn("too short", res.reason)

    def test_empty_fails(self):
        empty = Tum(np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4)), "e")
        res = evaluate_trajectory(empty, self.gt)
        self.assertFalse(res.ok)
        self.assertIn("empty", res.reason)

    def test_no_time_overlap_fails(self):
        run = self.run_of()
        run.stamps = run.stamps + 1000.0
        res = evaluate_trajectory(run, self.gt)
        self.assertFalse(res.ok)
        self.assertIn("no pose within", res.reason)

    def test_partial_overlap_uses_matched_part(self):
        run = self.run_of(n=250)
        res = evaluate_trajectory(run, self.gt)
        self.assertTrue(res.ok, res.reason)
        self.assertEqual(res.n_matched, 250)
        self.assertAlmostEqual(res.coverage, 249 / 499, places=6)

    def test_sparse_ground_truth_with_interpolation(self):
        # 1 Hz ground truth; estimate at 20 Hz, exact, but sampled 25 ms after
        # the ground-truth stamps: nearest matching pairs poses half a frame
        # apart, interpolation resamples the estimate at the right instants
        sparse = tum(*S.ground_truth(n=25, dt=1.0, t0=100.0))
        fine_t, fine_xyz, fine_rots = S.ground_truth(n=1000, dt=0.025, t0=100.0)
        run = tum(fine_t[1::2], fine_xyz[1::2], fine_rots[1::2])   # 100.025, 100.075, ...
        near = evaluate_trajectory(run, sparse, max_dt=0.03, sync_method="nearest")
        interp = evaluate_trajectory(run, sparse, max_dt=0.03, sync_method="interpolate")
        self.assertTrue(interp.ok, interp.reason)
        self.assertEqual(interp.n_matched, 24)   # the first stamp precedes the estimate
        self.assertLess(interp.ate_rmse, 0.01)
        self.assertGreater(near.ate_rmse, 5 * interp.ate_rmse)

if __name__ == "__main__":
    unittest.main()
