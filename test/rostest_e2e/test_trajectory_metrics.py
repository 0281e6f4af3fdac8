"""Numerical checks of trajectory_metrics (no ROS): the alignment recovers a
known rigid motion, noise shows up in the RMSE at its true size, and TUM
input is read by tools/evaluate's rules (bad lines refused naming the line)."""

import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import trajectory_metrics as tm  # noqa: E402


def rotation_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def street(n=400):
    s = np.linspace(0.0, 40.0, n)
    return np.column_stack([s, 2.0 * np.sin(0.2 * s), 0.3 * np.cos(0.5 * s)])


class AlignmentTest(unittest.TestCase):
    def test_recovers_a_known_rigid_motion(self):
        reference = street()
        rotation = rotation_about([0.2, -0.4, 1.0], 1.1)
        translation = np.array([5.0, -3.0, 0.7])
        # estimate = inverse motion applied to the reference
        estimate = (reference - translation) @ rotation
        r, t = tm.umeyama_se3(estimate, reference)
        np.testing.assert_allclose(r, rotation, atol=1e-9)
        np.testing.assert_allclose(t, translation, atol=1e-9)
        self.assertLess(tm.ate_rmse(estimate, reference), 1e-9)

    def test_rmse_of_isotropic_noise_is_its_size(self):
        rng = np.random.default_rng(4)
        reference = street(4000)
        sigma = 0.05
        estimate = reference @ rotation_about([0, 0, 1], 0.3).T + rng.normal(0, sigma, reference.shape)
        # 3D RMSE of N(0, sigma^2 I3) is sigma * sqrt(3); alignment removes only 6 dof
        self.assertAlmostEqual(tm.ate_rmse(estimate, reference), sigma * np.sqrt(3), delta=0.004)

    def test_a_mirror_image_is_not_aligned_away(self):
        reference = street()
        mirrored = reference * np.array([1.0, -1.0, 1.0])
        rotation, _ = tm.umeyama_se3(mirrored, reference)
        self.assertAlmostEqual(np.linalg.det(rotation), 1.0, places=9)
        # a reflection would fit exactly; a proper rotation leaves the y swing
        self.assertGreater(tm.ate_rmse(mirrored, reference), 0.2)

    def test_path_length_and_interpolation(self):
        stamps = np.array([0.0, 1.0, 2.0])
        positions = np.array([[0.0, 0, 0], [3.0, 4.0, 0], [3.0, 4.0, 2.0]])
        self.assertAlmostEqual(tm.path_length(positions), 7.0)
        got, inside = tm.interpolate_positions(stamps, positions, [0.5, 1.5, 2.5])
        np.testing.assert_allclose(got[:2], [[1.5, 2.0, 0.0], [3.0, 4.0, 1.0]])
        self.assertEqual(list(inside), [True, True, False])


class ReadTumTest(unittest.TestCase):
    def write(self, text):
        f = tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False)
        f.write(text)
        f.close()
        self.addCleanup(os.unlink, f.name)
        return f.name

    def test_reads_poses_and_skips_comments(self):
        path = self.write("# t x y z qx qy qz qw\n1.0 1 2 3 0 0 0 1\n1.1 2 3 4 0 0 0 1\n")
        stamps, positions = tm.read_tum(path)
        np.testing.assert_allclose(stamps, [1.0, 1.1])
        np.testing.assert_allclose(positions[1], [2, 3, 4])

    def test_short_line_names_file_and_line(self):
        path = self.write("1.0 1 2 3 0 0 0 1\n1.1 2 3\n")
        with self.assertRaisesRegex(tm.TrajectoryError, r":2: expected 8 fields"):
            tm.read_tum(path)

    def test_rules_of_tools_evaluate_sorted_repeats_once(self):
        path = self.write("1.0 1 2 3 0 0 0 1\n0.9 2 3 4 0 0 0 1\n1.0 9 9 9 0 0 0 1\n")
        stamps, positions = tm.read_tum(path)
        np.testing.assert_allclose(stamps, [0.9, 1.0])
        np.testing.assert_allclose(positions, [[2, 3, 4], [1, 2, 3]])

    def test_one_pose_is_too_few(self):
        with self.assertRaisesRegex(tm.TrajectoryError, "fewer than 2 poses"):
            tm.read_tum(self.write("1.0 1 2 3 0 0 0 1\n"))


if __name__ == "__main__":
    unittest.main()
