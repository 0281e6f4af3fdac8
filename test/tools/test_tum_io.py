"""TUM trajectory reading."""

import os
import tempfile
import unittest

import numpy as np

import synthetic  # noqa: F401  (puts tools/ on sys.path)
from evaluation.errors import InputError
from evaluation.tum_io import read_tum, to_evo, write_tum


class TumIoTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def write(self, text, name="traj.txt"):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_round_trip(self):
        path = os.path.join(self.tmp.name, "t.txt")
        stamps = np.array([1.0, 1.05, 1.1])
        xyz = np.arange(9, dtype=float).reshape(3, 3)
        q = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
        write_tum(path, stamps, xyz, q)
        tum = read_tum(path)
        np.testing.assert_allclose(tum.stamps, stamps)
        np.testing.assert_allclose(tum.xyz, xyz)
        np.testing.assert_allclose(tum.quat_xyzw, q)
        traj = to_evo(tum)
        np.testing.assert_allclose(traj.orientations_quat_wxyz[0], [1, 0, 0, 0])

    def test_comments_blank_lines_commas_and_unsorted(self):
        path = self.write("# t x y z qx qy qz qw\n\n"
                          "2.0 1 2 3 0 0 0 2\n"
                          "1.0,0,0,0,0,0,0,1\n"
                          "2.0 9 9 9 0 0 0 1\n")
        tum = read_tum(path)
        self.assertEqual(len(tum), 2)          # repeated stamp dropped
        np.testing.assert_allclose(tum.stamps, [1.0, 2.0])
        np.testing.assert_allclose(tum.xyz[1], [1, 2, 3])
        np.testing.assert_allclose(tum.quat_xyzw[1], [0, 0, 0, 1])  # normalized

    def test_bad_line_names_file_and_line(self):
        path = self.write("1.0 0 0 0 0 0 0 1\n2.0 0 0 zero 0 0 0 1\n")
        with self.assertRaises(InputError) as cm:
            read_tum(path)
        self.assertIn(f"{path}:2:", str(cm.exception))

    def test_wrong_field_count(self):
        path = self.write("1.0 0 0 0 0 0 0 1\n\n2.0 0 0 0 0 0 1\n")
        with self.assertRaises(InputError) as cm:
            read_tum(path)
        self.assertIn(f"{path}:3:", str(cm.exception))
        self.assertIn("8 fields", str(cm.exception))

    def test_missing_file(self):
        with self.assertRaises(InputError) as cm:
            read_tum(os.path.join(self.tmp.name, "nope.txt"))
        self.assertIn("not found", str(cm.exception))

    def test_empty_file(self):
        self.assertEqual(len(read_tum(self.write("# nothing\n"))), 0)


if __name__ == "__main__":
    unittest.main()
