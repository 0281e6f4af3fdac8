#!/usr/bin/python3
"""rostest checker of the end-to-end run (e2e_sim.test): listens to the
estimator's odometry while the simulator bag plays at 1x, then checks that

  - odometry arrives after initialization at about the feature rate (`freq`
    of the config, 10 Hz), both by header stamps (no frame silently lost)
    and by arrival on the wall clock (the nodes keep up with the bag);
  - every pose is finite, the quaternion unit, the frame ids world/body;
  - the twist is the velocity in the body (child) frame, as REP 105 has it:
    it matches the finite-difference velocity of the positions rotated into
    the body frame;
  - with vins_odometry_topic set (the estimator's ~vins_topics): VINS-Fusion's
    odometry topic carries the same poses, labelled world -> world with the
    world-frame velocity, as VINS-Fusion's own;
  - the ATE RMSE after SE(3) alignment (Umeyama) against groundtruth.txt is
    below ~max_ate_fraction of the ground-truth path length over the
    evaluated span;
  - with camera_pose_topic set (and meta, the sequence's meta.json):
    each frame's camera pose is its body pose times the extrinsic;
  - with imu_propagate_topic set: the state at IMU rate comes faster than
    min_imu_rate (by stamps), world -> body, and stays close to the frames'
    odometry between them.

Private parameters: groundtruth (TUM file, required), odometry_topic,
vins_odometry_topic, imu_propagate_topic, camera_pose_topic (empty: not checked), meta, min_rate, min_imu_rate, max_rate, max_ate_fraction, max_start_delay (s of bag time from the
first ground-truth pose to the first odometry), drain (s of wall time to wait
after the bag clock reached the end), timeout (s of wall time overall).
The figures are printed so that the test log records them.
"""

import json
import math
import os
import sys
import threading
import time
import unittest

try:
    import numpy  # noqa: F401
except ImportError:
    # Debian's python3 has rospy but no numpy; the project venv
    # (--system-site-packages) has both. Same process id, same arguments.
    _venv = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".venv", "bin", "python")
    if os.path.exists(_venv) and not os.environ.get("E2VINS_E2E_REEXEC"):
        os.environ["E2VINS_E2E_REEXEC"] = "1"
        os.execv(_venv, [_venv] + sys.argv)
    sys.exit("e2e_odometry_check: numpy is missing and there is no project venv at %s (run make deps)" % _venv)

import numpy as np  # noqa: E402
import rospy  # noqa: E402
import rostest  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import trajectory_metrics as tm  # noqa: E402

PKG = "e2vins"


class Recorder:
    """Odometry and bag clock as they arrive (callbacks run on rospy threads)."""

    def __init__(self, odometry_topic, vins_odometry_topic="", imu_propagate_topic="", camera_pose_topic=""):
        self.lock = threading.Lock()
        self.camera = {}  # stamp -> (frame_id, child_frame_id, position, quaternion x y z w)
        self.imu_stamps, self.imu_positions, self.imu_frames = [], [], set()
        self.stamps, self.positions, self.quaternions, self.twists = [], [], [], []
        self.vins = {}  # stamp -> (frame_id, child_frame_id, position, twist) on VINS-Fusion's topic
        self.arrival_wall, self.lag, self.nsec = [], [], []
        self.bad = []  # one line per malformed message
        self.clock = 0.0
        self.clock_wall = time.monotonic()
        rospy.Subscriber(odometry_topic, Odometry, self.on_odometry, queue_size=1000)
        rospy.Subscriber("/clock", Clock, self.on_clock, queue_size=10)
        if vins_odometry_topic:
            rospy.Subscriber(vins_odometry_topic, Odometry, self.on_vins_odometry, queue_size=1000)
        if imu_propagate_topic:
            rospy.Subscriber(imu_propagate_topic, Odometry, self.on_imu_propagate, queue_size=5000)
        if camera_pose_topic:
            rospy.Subscriber(camera_pose_topic, Odometry, self.on_camera_pose, queue_size=1000)

    def on_camera_pose(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with self.lock:
            self.camera[msg.header.stamp.to_nsec()] = (msg.header.frame_id, msg.child_frame_id,
                                                       [p.x, p.y, p.z], [q.x, q.y, q.z, q.w])

    def on_imu_propagate(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            self.imu_stamps.append(msg.header.stamp.to_sec())
            self.imu_positions.append([p.x, p.y, p.z])
            self.imu_frames.add((msg.header.frame_id, msg.child_frame_id))

    def on_clock(self, msg):
        with self.lock:
            t = msg.clock.to_sec()
            if t > self.clock:
                self.clock, self.clock_wall = t, time.monotonic()

    def on_vins_odometry(self, msg):
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        with self.lock:
            self.vins[msg.header.stamp.to_nsec()] = (msg.header.frame_id, msg.child_frame_id,
                                                     [p.x, p.y, p.z], [v.x, v.y, v.z])

    def on_odometry(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
        twist = msg.twist.twist.linear
        stamp = msg.header.stamp.to_sec()
        with self.lock:
            lag = self.clock - stamp if self.clock > 0 else float("nan")
            if not all(math.isfinite(v) for v in values + [twist.x, twist.y, twist.z]):
                self.bad.append("t %.9f: non-finite pose or velocity %r" % (stamp, values))
                return
            norm = math.sqrt(sum(v * v for v in values[3:]))
            if abs(norm - 1.0) > 1e-3:
                self.bad.append("t %.9f: quaternion norm %.6f" % (stamp, norm))
            if msg.header.frame_id != "world" or msg.child_frame_id != "body":
                self.bad.append("t %.9f: frames %r -> %r, expected 'world' -> 'body'"
                                % (stamp, msg.header.frame_id, msg.child_frame_id))
            if self.stamps and stamp <= self.stamps[-1]:
                self.bad.append("t %.9f: not after the previous odometry %.9f" % (stamp, self.stamps[-1]))
            self.stamps.append(stamp)
            self.positions.append(values[:3])
            self.quaternions.append(values[3:])
            self.twists.append([twist.x, twist.y, twist.z])
            self.nsec.append(msg.header.stamp.to_nsec())
            self.arrival_wall.append(time.monotonic())
            self.lag.append(lag)


def rotation_matrices(quaternions):
    """(n, 3, 3) rotations of (n, 4) quaternions x y z w."""
    x, y, z, w = (quaternions[:, i] for i in range(4))
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1)], axis=1)


def param(name, default):
    return rospy.get_param("~" + name, default)


class EndToEndOdometryTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("e2e_odometry_check")
        cls.gt_path = param("groundtruth", "")
        if not cls.gt_path:
            raise tm.TrajectoryError("e2e_odometry_check: private parameter ~groundtruth is not set")
        cls.gt_stamps, cls.gt_positions = tm.read_tum(cls.gt_path)
        cls.vins_topic = param("vins_odometry_topic", "")
        cls.imu_topic = param("imu_propagate_topic", "")
        cls.camera_topic = param("camera_pose_topic", "")
        cls.recorder = Recorder(param("odometry_topic", "/e2vins_estimator/odometry"), cls.vins_topic,
                                cls.imu_topic, cls.camera_topic)
        bag_end = cls.gt_stamps[-1]
        drain, timeout = float(param("drain", 3.0)), float(param("timeout", 120.0))
        started = time.monotonic()
        cls.reason = "ROS shut down before the bag ended (did a required node die?)"
        # Wait for the bag clock to reach the last ground-truth pose, then let
        # the last frames through; stop early if the clock stalls for good.
        while not rospy.is_shutdown():
            now = time.monotonic()
            with cls.recorder.lock:
                clock, clock_wall = cls.recorder.clock, cls.recorder.clock_wall
            if clock >= bag_end - 0.06:
                cls.reason = "bag ended"
                time.sleep(drain)
                break
            if clock > 0 and now - clock_wall > 10.0:
                cls.reason = "bag clock stalled at %.3f (bag ends %.3f)" % (clock, bag_end)
                break
            if now - started > timeout:
                cls.reason = "timeout after %.0f s at bag clock %.3f" % (timeout, clock)
                break
            time.sleep(0.1)
        with cls.recorder.lock:
            r = cls.recorder
            cls.stamps = np.array(r.stamps)
            cls.positions = np.array(r.positions).reshape(-1, 3)
            cls.quaternions = np.array(r.quaternions).reshape(-1, 4)
            cls.twists = np.array(r.twists).reshape(-1, 3)
            cls.nsec = list(r.nsec)
            cls.vins = dict(r.vins)
            cls.arrival = np.array(r.arrival_wall)
            cls.lag = np.array(r.lag)
            cls.bad = list(r.bad)
            cls.imu_stamps = np.array(r.imu_stamps)
            cls.imu_positions = np.array(r.imu_positions).reshape(-1, 3)
            cls.imu_frames = set(r.imu_frames)
            cls.camera = dict(r.camera)
        print("e2e: %s; %d odometry messages" % (cls.reason, len(cls.stamps)))

    def require_odometry(self, minimum=30):
        self.assertGreaterEqual(len(self.stamps), minimum,
                                "only %d odometry messages (%s): did the estimator initialize?"
                                % (len(self.stamps), self.reason))

    def test_odometry_starts_soon_after_the_bag(self):
        self.require_odometry(1)
        delay = self.stamps[0] - self.gt_stamps[0]
        print("e2e: first odometry %.2f s after the first ground-truth pose" % delay)
        self.assertLess(delay, float(param("max_start_delay", 4.0)))

    def test_rate_after_initialization(self):
        self.require_odometry()
        lo, hi = float(param("min_rate", 7.0)), float(param("max_rate", 12.0))
        n = len(self.stamps)
        stamp_rate = (n - 1) / (self.stamps[-1] - self.stamps[0])
        arrival_rate = (n - 1) / (self.arrival[-1] - self.arrival[0])
        gaps = np.diff(self.stamps)
        finite_lag = self.lag[np.isfinite(self.lag)]
        print("e2e: rate %.2f Hz by stamps, %.2f Hz by arrival; largest gap %.3f s; "
              "lag behind the bag clock median %.3f s, max %.3f s"
              % (stamp_rate, arrival_rate, gaps.max(), np.median(finite_lag) if len(finite_lag) else -1,
                 finite_lag.max() if len(finite_lag) else -1))
        self.assertTrue(lo <= stamp_rate <= hi, "rate by stamps %.2f Hz not in [%g, %g]" % (stamp_rate, lo, hi))
        self.assertTrue(lo <= arrival_rate <= hi,
                        "arrival rate %.2f Hz not in [%g, %g]: the nodes do not keep up" % (arrival_rate, lo, hi))
        self.assertLess(gaps.max(), 1.0, "odometry stopped for %.2f s" % gaps.max())

    def test_poses_are_well_formed(self):
        self.require_odometry(1)
        self.assertEqual(self.bad, [], "%d malformed odometry messages, first: %s"
                         % (len(self.bad), self.bad[0] if self.bad else ""))

    def test_twist_is_in_the_body_frame(self):
        self.require_odometry()
        t, p = self.stamps, self.positions
        dt = t[2:] - t[:-2]
        v_world = (p[2:] - p[:-2]) / dt[:, None]  # central differences at the interior poses
        R = rotation_matrices(self.quaternions[1:-1])
        v_body = np.einsum("nji,nj->ni", R, v_world)  # R^T v
        twist = self.twists[1:-1]
        keep = dt < 0.5  # not across a gap or a reset
        self.assertGreaterEqual(keep.sum(), 20)
        speed = np.median(np.linalg.norm(v_world[keep], axis=1))
        err_body = np.median(np.linalg.norm(twist[keep] - v_body[keep], axis=1))
        err_world = np.median(np.linalg.norm(twist[keep] - v_world[keep], axis=1))
        frame_change = np.median(np.linalg.norm(v_body[keep] - v_world[keep], axis=1))
        print("e2e: twist vs finite differences: median error %.3f m/s in the body frame, %.3f m/s in the "
              "world frame (median speed %.2f m/s, body and world velocity differ by %.2f m/s)"
              % (err_body, err_world, speed, frame_change))
        self.assertGreater(frame_change, 0.2, "body and world velocity hardly differ: the frame cannot be told")
        self.assertLess(err_body, 0.1 * speed)
        # the body frame fits clearly better than the world frame would
        self.assertLess(err_body, 0.5 * err_world)

    def test_vins_fusion_topic(self):
        if not self.vins_topic:
            self.skipTest("no vins_odometry_topic")
        self.require_odometry()
        matched = 0
        R = rotation_matrices(self.quaternions)
        for k, stamp in enumerate(self.nsec):
            if stamp not in self.vins:
                continue
            frame, child, position, twist = self.vins[stamp]
            self.assertEqual((frame, child), ("world", "world"), "VINS-Fusion labels its odometry world -> world")
            self.assertLess(np.abs(np.array(position) - self.positions[k]).max(), 1e-9)
            self.assertLess(np.abs(np.array(twist) - R[k] @ self.twists[k]).max(), 1e-6, "world-frame velocity")
            matched += 1
        print("e2e: %d of %d odometry messages also on %s" % (matched, len(self.nsec), self.vins_topic))
        self.assertGreaterEqual(matched, len(self.nsec) - 2)

    def test_imu_rate_state(self):
        """imu_propagate: the latest state at IMU rate, between the frames' odometry."""
        if not self.imu_topic:
            self.skipTest("no imu_propagate_topic")
        self.require_odometry()
        n = len(self.imu_stamps)
        self.assertGreaterEqual(n, 100, "only %d messages on %s" % (n, self.imu_topic))
        self.assertEqual(self.imu_frames, {("world", "body")})
        self.assertTrue(np.all(np.diff(self.imu_stamps) > 0), "stamps not increasing")
        rate = (n - 1) / (self.imu_stamps[-1] - self.imu_stamps[0])
        odometry_at, inside = tm.interpolate_positions(self.stamps, self.positions, self.imu_stamps)
        gaps = np.linalg.norm(self.imu_positions[inside] - odometry_at[inside], axis=1)
        print("e2e: %s %.1f Hz by stamps (%d messages); off the frames' odometry by median %.3f m, "
              "95th percentile %.3f m" % (self.imu_topic, rate, n, np.median(gaps), np.percentile(gaps, 95)))
        self.assertGreater(rate, float(param("min_imu_rate", 150.0)))
        self.assertGreaterEqual(inside.sum(), n // 2)
        self.assertLess(np.median(gaps), 0.05)
        self.assertLess(np.percentile(gaps, 95), 0.3)

    def test_camera_pose(self):
        """camera_pose: the body pose times the config's extrinsic (cam0), per frame."""
        if not self.camera_topic:
            self.skipTest("no camera_pose_topic")
        self.require_odometry()
        with open(param("meta", "")) as f:  # the simulator's meta.json: the config's extrinsic
            body_T_cam = np.array(json.load(f)["body_T_cam0"], dtype=float).reshape(4, 4)
        R = rotation_matrices(self.quaternions)
        matched = 0
        for k, stamp in enumerate(self.nsec):
            if stamp not in self.camera:
                continue
            frame, child, position, quaternion = self.camera[stamp]
            self.assertEqual((frame, child), ("world", "camera"))
            expected_p = self.positions[k] + R[k] @ body_T_cam[:3, 3]
            expected_R = R[k] @ body_T_cam[:3, :3]
            self.assertLess(np.abs(np.array(position) - expected_p).max(), 1e-6)
            self.assertLess(np.abs(rotation_matrices(np.array([quaternion]))[0] - expected_R).max(), 1e-6)
            matched += 1
        print("e2e: %d of %d odometry messages with a camera pose on %s" % (matched, len(self.nsec), self.camera_topic))
        self.assertGreaterEqual(matched, len(self.nsec) - 2)

    def test_ate_against_ground_truth(self):
        self.require_odometry()
        reference, inside = tm.interpolate_positions(self.gt_stamps, self.gt_positions, self.stamps)
        self.assertGreaterEqual(inside.sum(), 30, "odometry stamps do not overlap the ground truth")
        estimate, reference = self.positions[inside], reference[inside]
        ate = tm.ate_rmse(estimate, reference)
        length = tm.path_length(reference)
        bound = float(param("max_ate_fraction", 0.05)) * length
        print("e2e: ATE RMSE %.3f m over %.1f m (%.2f %% of the path; bound %.2f m) from %d poses"
              % (ate, length, 100.0 * ate / length, bound, len(estimate)))
        self.assertGreater(length, 5.0, "ground truth hardly moves over the run (%.2f m)" % length)
        self.assertLess(ate, bound)


if __name__ == "__main__":
    rostest.rosrun(PKG, "e2e_odometry", EndToEndOdometryTest, sys.argv)
