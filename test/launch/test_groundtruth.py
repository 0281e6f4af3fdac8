"""Ground-truth conversion (tools/groundtruth): bags and text files to TUM,
and the yaw + translation overlay used for the rviz path.

Run with Debian's python (rosbag): /usr/bin/python3 -m unittest discover -s test/launch
"""

import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tools", "groundtruth"))

from alignment import align_to_estimate, align_to_first  # noqa: E402
from pose_messages import read_bag_poses  # noqa: E402
from pose_text import read_pose_text, write_tum  # noqa: E402
from poses import (GroundTruthError, Pose, format_stamp, interpolate, normalized, quat_conj,  # noqa: E402
                   quat_from_yaw, quat_mul, rotate, stamp_from_text, yaw_of)

BAG_TO_TUM = os.path.join(REPO, "tools", "bag_to_tum")
T0_NS = 1600000000 * 1000000000 + 123456789


def random_trajectory(n, seed):
    """n poses 0.1 s apart, unit quaternions with all four components used."""
    rng = random.Random(seed)
    poses = []
    for i in range(n):
        q = normalized([rng.uniform(-1, 1) for _ in range(4)])
        p = tuple(rng.uniform(-50, 50) for _ in range(3))
        poses.append(Pose(T0_NS + i * 100000000 + rng.randint(0, 999), p, q))
    return poses


def same_rotation(a, b):
    return abs(abs(sum(x * y for x, y in zip(a, b))) - 1.0) < 1e-9


def read_tum_rows(path):
    with open(path) as f:
        return [line.split() for line in f if line.strip() and not line.startswith("#")]


def run_tool(*args):
    return subprocess.run([BAG_TO_TUM] + list(args), capture_output=True, text=True)


class StampTest(unittest.TestCase):
    def test_decimal_seconds_are_exact(self):
        self.assertEqual(stamp_from_text("1600000000.123456789"), 1600000000123456789)
        self.assertEqual(format_stamp(1600000000000000001), "1600000000.000000001")
        self.assertEqual(stamp_from_text("12.5"), 12500000000)

    def test_integer_nanoseconds_are_recognized(self):
        self.assertEqual(stamp_from_text("1403636579758555392"), 1403636579758555392)

    def test_bad_stamp_is_an_error(self):
        with self.assertRaises(GroundTruthError):
            stamp_from_text("abc")
        with self.assertRaises(GroundTruthError):
            stamp_from_text("-1.0")


class TextConversionTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.truth = random_trajectory(20, seed=3)

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, lines):
        path = os.path.join(self.dir.name, name)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        return path

    def assert_matches_truth(self, poses):
        self.assertEqual(len(poses), len(self.truth))
        for got, want in zip(poses, self.truth):
            self.assertEqual(got.stamp_ns, want.stamp_ns)
            for a, b in zip(got.p, want.p):
                self.assertAlmostEqual(a, b, places=9)
            self.assertTrue(same_rotation(got.q, want.q), (got.q, want.q))

    def rows(self, sep, order="xyzw"):
        out = []
        for p in self.truth:
            q = p.q if order == "xyzw" else (p.q[3],) + p.q[:3]
            out.append(sep.join([format_stamp(p.stamp_ns)] + ["%.12f" % v for v in p.p + q]))
        return out

    def test_comma_separated_with_named_header_in_wxyz(self):
        path = self.write("gt.txt", ["timestamp,x,y,z,qw,qx,qy,qz"] + self.rows(",", "wxyz"))
        self.assert_matches_truth(read_pose_text(path))

    def test_space_separated_tum_with_comment_header(self):
        path = self.write("gt.txt", ["# t tx ty tz qx qy qz qw", ""] + self.rows(" "))
        self.assert_matches_truth(read_pose_text(path))

    def test_euroc_style_header_with_units_and_extra_columns(self):
        header = "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1]"
        rows = []
        for p in self.truth:
            vals = [str(p.stamp_ns)] + ["%.12f" % v for v in p.p + (p.q[3],) + p.q[:3]] + ["0.5"]
            rows.append(",".join(vals))
        self.assert_matches_truth(read_pose_text(self.write("gt.csv", [header] + rows)))

    def test_headerless_wxyz_needs_the_option(self):
        path = self.write("gt.txt", self.rows("\t", "wxyz"))
        self.assert_matches_truth(read_pose_text(path, quat_order="wxyz"))
        wrong = read_pose_text(path, quat_order="xyzw")
        self.assertFalse(all(same_rotation(a.q, b.q) for a, b in zip(wrong, self.truth)))

    def test_unsorted_and_repeated_lines_are_sorted_and_deduplicated(self):
        rows = self.rows(" ")
        shuffled = rows[10:] + rows[:10] + rows[3:5]
        self.assert_matches_truth(read_pose_text(self.write("gt.txt", shuffled)))

    def test_tool_writes_tum_with_nine_decimals(self):
        src = self.write("gt.txt", ["time;x;y;z;qx;qy;qz;qw"] + self.rows(";"))
        out = os.path.join(self.dir.name, "out", "groundtruth.txt")
        result = run_tool("--gt-txt", src, "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        rows = read_tum_rows(out)
        self.assertEqual(len(rows), len(self.truth))
        for row, want in zip(rows, self.truth):
            self.assertEqual(len(row), 8)
            self.assertEqual(row[0], format_stamp(want.stamp_ns))
            self.assertEqual(len(row[0].split(".")[1]), 9)
            self.assertAlmostEqual(float(row[1]), want.p[0], places=8)
        self.assert_matches_truth(read_pose_text(out))

    def test_bad_lines_give_one_line_errors_naming_file_and_line(self):
        rows = self.rows(" ")
        cases = {
            "short.txt": rows[:2] + ["1600000001.0 1 2 3 0 0"],
            "text.txt": rows[:2] + ["oops 1 2 3 0 0 0 1"],
            "zero_q.txt": rows[:2] + ["1600000009.0 1 2 3 0 0 0 0"],
            "nan.txt": rows[:2] + ["1600000009.0 nan 2 3 0 0 0 1"],
            "empty.txt": ["# nothing"],
        }
        for name, lines in cases.items():
            path = self.write(name, lines)
            with self.assertRaises(GroundTruthError) as ctx:
                read_pose_text(path)
            message = str(ctx.exception)
            self.assertIn(path, message)
            self.assertNotIn("\n", message)
            if name != "empty.txt":
                self.assertIn(":3:", message, name)
            result = run_tool("--gt-txt", path, "--out", os.path.join(self.dir.name, "x.txt"))
            self.assertEqual(result.returncode, 1)
            self.assertEqual(len(result.stderr.strip().splitlines()), 1, result.stderr)
            self.assertNotIn("Traceback", result.stderr)

    def test_missing_file(self):
        result = run_tool("--gt-txt", os.path.join(self.dir.name, "none.txt"), "--out", "/dev/null")
        self.assertEqual(result.returncode, 1)
        self.assertIn("not found", result.stderr)


class BagConversionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rosbag
        import rospy
        from geometry_msgs.msg import PoseStamped, TransformStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu

        cls.dir = tempfile.TemporaryDirectory()
        cls.odom_truth = random_trajectory(30, seed=1)
        cls.pose_truth = random_trajectory(25, seed=2)
        cls.tf_truth = random_trajectory(10, seed=4)

        def stamp(ns):
            return rospy.Time(ns // 1000000000, ns % 1000000000)

        cls.bag = os.path.join(cls.dir.name, "gt.bag")
        with rosbag.Bag(cls.bag, "w") as bag:
            for p in cls.odom_truth:
                m = Odometry()
                m.header.stamp, m.header.frame_id = stamp(p.stamp_ns), "world"
                m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = p.p
                o = m.pose.pose.orientation
                o.x, o.y, o.z, o.w = p.q
                # recorded later than stamped: the header stamp must win
                bag.write("/odometry", m, stamp(p.stamp_ns + 7000000))
            for p in cls.pose_truth:
                m = PoseStamped()
                m.header.stamp = stamp(p.stamp_ns)
                m.pose.position.x, m.pose.position.y, m.pose.position.z = p.p
                o = m.pose.orientation
                o.x, o.y, o.z, o.w = p.q
                bag.write("/vicon/pose", m, stamp(p.stamp_ns))
            for p in cls.tf_truth:
                m = TransformStamped()
                m.header.stamp = stamp(p.stamp_ns)
                t = m.transform.translation
                t.x, t.y, t.z = p.p
                r = m.transform.rotation
                r.x, r.y, r.z, r.w = p.q
                bag.write("/mocap/tf", m, stamp(p.stamp_ns))
            imu = Imu()
            imu.header.stamp = stamp(T0_NS)
            bag.write("/imu0", imu, stamp(T0_NS))

        cls.single = os.path.join(cls.dir.name, "single.bag")
        with rosbag.Bag(cls.single, "w") as bag:
            for p in cls.pose_truth[:5]:
                m = PoseStamped()
                m.header.stamp = stamp(p.stamp_ns)
                m.pose.position.x, m.pose.position.y, m.pose.position.z = p.p
                o = m.pose.orientation
                o.x, o.y, o.z, o.w = p.q
                bag.write("/gt", m, stamp(p.stamp_ns))
            bag.write("/imu0", imu, stamp(T0_NS))

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def check_file(self, path, truth):
        rows = read_tum_rows(path)
        self.assertEqual(len(rows), len(truth))
        for row, want in zip(rows, truth):
            self.assertEqual(row[0], format_stamp(want.stamp_ns))
            for got, exp in zip(row[1:4], want.p):
                self.assertAlmostEqual(float(got), exp, places=8)
            q = tuple(float(x) for x in row[4:8])
            for got, exp in zip(q, want.q):
                self.assertAlmostEqual(got, exp, places=8)

    def test_odometry_topic(self):
        out = os.path.join(self.dir.name, "odom.txt")
        result = run_tool("--bag", self.bag, "--topic", "/odometry", "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("30 poses", result.stdout)
        self.check_file(out, self.odom_truth)

    def test_pose_stamped_topic(self):
        out = os.path.join(self.dir.name, "pose.txt")
        result = run_tool("--bag", self.bag, "--topic", "/vicon/pose", "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.check_file(out, self.pose_truth)

    def test_transform_stamped_topic(self):
        topic, poses = read_bag_poses(self.bag, "/mocap/tf")
        self.assertEqual(topic, "/mocap/tf")
        self.assertEqual([p.stamp_ns for p in poses], [p.stamp_ns for p in self.tf_truth])

    def test_only_pose_topic_is_found_without_topic(self):
        topic, poses = read_bag_poses(self.single)
        self.assertEqual(topic, "/gt")
        self.assertEqual(len(poses), 5)

    def test_errors_name_the_problem(self):
        cases = [
            (["--topic", "/nope"], "no topic /nope"),
            (["--topic", "/imu0"], "sensor_msgs/Imu"),
            ([], "several pose-like topics"),
        ]
        for extra, needle in cases:
            result = run_tool("--bag", self.bag, *extra, "--out", os.path.join(self.dir.name, "e.txt"))
            self.assertEqual(result.returncode, 1, extra)
            self.assertIn(needle, result.stderr)
            self.assertEqual(len(result.stderr.strip().splitlines()), 1, result.stderr)
        broken = os.path.join(self.dir.name, "broken.bag")
        with open(broken, "w") as f:
            f.write("not a bag")
        result = run_tool("--bag", broken, "--out", os.path.join(self.dir.name, "e.txt"))
        self.assertEqual(result.returncode, 1)
        self.assertIn("cannot open bag", result.stderr)


class AlignmentTest(unittest.TestCase):
    def setUp(self):
        rng = random.Random(5)
        self.truth = []
        yaw0 = 1.1
        for i in range(50):
            yaw = yaw0 + 0.02 * i
            tilt = normalized((0.05, -0.03, 0.0, 1.0))  # some roll/pitch that must survive
            q = quat_mul(quat_from_yaw(yaw), tilt)
            p = (10.0 + i * math.cos(yaw), -4.0 + i * math.sin(yaw), 2.0 + 0.1 * rng.random())
            self.truth.append(Pose(T0_NS + i * 50000000, p, q))

    def assert_rigid(self, a, b):
        """Distances and relative rotations are unchanged by the overlay."""
        for i, j in ((0, 10), (5, 49), (20, 21)):
            self.assertAlmostEqual(math.dist(a[i].p, a[j].p), math.dist(b[i].p, b[j].p), places=9)
            self.assertTrue(same_rotation(quat_mul(quat_conj(a[i].q), a[j].q), quat_mul(quat_conj(b[i].q), b[j].q)))
        for x, y in zip(a, b):  # heights: only a shift (rotation about z)
            self.assertAlmostEqual(x.p[2] - a[0].p[2], y.p[2] - b[0].p[2], places=9)

    def test_first_pose_lands_on_origin_with_zero_yaw(self):
        aligned = align_to_first(self.truth)
        self.assertLess(max(abs(c) for c in aligned[0].p), 1e-9)
        self.assertAlmostEqual(yaw_of(aligned[0].q), 0.0, places=9)
        # roll/pitch kept: gravity direction in the body frame unchanged
        g_before = rotate(quat_conj(self.truth[0].q), (0, 0, 1))
        g_after = rotate(quat_conj(aligned[0].q), (0, 0, 1))
        for u, v in zip(g_before, g_after):
            self.assertAlmostEqual(u, v, places=9)
        self.assert_rigid(aligned, self.truth)

    def test_pose_at_estimate_stamp_lands_on_estimate(self):
        stamp = (self.truth[12].stamp_ns + self.truth[13].stamp_ns) // 2
        estimate = Pose(stamp, (3.0, 4.0, -1.0), quat_from_yaw(-0.4))
        aligned = align_to_estimate(self.truth, estimate)
        at = interpolate(aligned, stamp)
        for u, v in zip(at.p, estimate.p):
            self.assertAlmostEqual(u, v, places=6)
        self.assertAlmostEqual(yaw_of(at.q), -0.4, places=6)
        self.assert_rigid(aligned, self.truth)

    def test_interpolation_midway(self):
        a, b = self.truth[3], self.truth[4]
        mid = interpolate(self.truth, (a.stamp_ns + b.stamp_ns) // 2)
        for u, x, y in zip(mid.p, a.p, b.p):
            self.assertAlmostEqual(u, 0.5 * (x + y), places=9)
        self.assertAlmostEqual(yaw_of(mid.q), 0.5 * (yaw_of(a.q) + yaw_of(b.q)), places=4)

    def test_written_file_round_trips(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "a.txt")
            write_tum(path, self.truth)
            back = read_pose_text(path)
        self.assertEqual([p.stamp_ns for p in back], [p.stamp_ns for p in self.truth])
        for x, y in zip(back, self.truth):
            self.assertTrue(same_rotation(x.q, y.q))


if __name__ == "__main__":
    unittest.main()
