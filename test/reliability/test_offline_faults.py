#!/usr/bin/python3
"""Faulty bags through e2vins_offline: every run exits 0, writes a
trajectory without NaN, counts each fault by kind in summary.json, resets
and re-initializes where the data demands it. One simulator bag, faults
injected by tools/fault_inject, one runner call per group of faults that
cannot disturb each other."""
import math
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reliability_util as ru  # noqa: E402

WORK = tempfile.mkdtemp(prefix="e2vins_reliability_")


def tearDownModule():
    shutil.rmtree(WORK, ignore_errors=True)


class FaultRun(unittest.TestCase):
    """Subclasses set BASE, FAULTS, AT and optionally CONFIG overrides and
    POSITIONAL_CONFIG (the config as the runner's plain argument)."""
    BASE, FAULTS, AT, CONFIG, POSITIONAL_CONFIG = None, (), 3.0, {}, False

    @classmethod
    def setUpClass(cls):
        if cls.BASE is None:
            raise unittest.SkipTest("base class")
        base = ru.base_sequence(cls.BASE)
        work = os.path.join(WORK, cls.__name__)
        os.makedirs(work)
        cls.base_dir = base
        cls.bag, cls.manifest = ru.inject(base, work, cls.FAULTS, cls.AT)
        config = ru.config_with(base, os.path.join(work, "config"), **cls.CONFIG)
        cls.out = ru.Run(config, cls.bag, os.path.join(work, "out"), positional_config=cls.POSITIONAL_CONFIG)
        cls.t0 = cls.manifest["t0"]
        shutil.rmtree(os.path.join(work, "faulty.bag"), ignore_errors=True)
        if os.path.exists(cls.bag):
            os.remove(cls.bag)  # the bags are big; the outputs are what we check

    def injected(self, fault, key):
        return self.manifest["faults"][fault][key]

    def test_runs_cleanly(self):
        self.assertEqual(self.out.returncode, 0, "\n".join(self.out.log[-20:]))
        self.assertTrue(self.out.summary, "summary.json missing")
        self.assertTrue(self.out.trajectory_written, "trajectory_tum.txt missing")
        self.assertTrue(self.out.all_finite(), "NaN/Inf in trajectory_tum.txt")
        self.assertTrue(self.out.summary["initialized"], "never initialized")
        self.assertGreater(len(self.out.trajectory), 20)
        self.assertEqual(self.out.summary["poses_written"], len(self.out.trajectory))

    def test_vio_csv_matches_trajectory(self):
        """vio.csv (VINS-Fusion's columns) holds the poses of trajectory_tum.txt."""
        self.assertTrue(self.out.vio_written, "vio.csv missing")
        vio = ru.read_vio(self.out.vio_path)
        self.assertEqual(len(vio), len(self.out.trajectory))
        for (t_ns, v), (t, pose) in zip(vio, self.out.trajectory):
            self.assertAlmostEqual(t_ns * 1e-9, t, delta=1e-6)
            # vio.csv: px py pz qw qx qy qz; TUM: tx ty tz qx qy qz qw
            expected = pose[:3] + [pose[6]] + pose[3:6]
            for got, want in zip(v[:7], expected):
                self.assertAlmostEqual(got, want, delta=2e-9, msg="t %.9f: %r vs %r" % (t, v[:7], expected))
            self.assertTrue(all(math.isfinite(x) for x in v[7:]), "t %.9f: velocity %r" % (t, v[7:]))

    def assertPosesAfter(self, rel_time, at_least=10):
        after = [t for t in self.out.pose_times() if t - self.t0 > rel_time]
        self.assertGreaterEqual(len(after), at_least, "poses after t0+%.1f s: %d" % (rel_time, len(after)))


class ImuAndImageValues(FaultRun):
    """Bad values and stamps that are dropped (or kept and noted) one by one."""
    BASE = "noev12"
    FAULTS = ("imu_nan", "imu_inf", "imu_duplicate", "imu_backwards", "imu_saturated",
              "image_wrong_size", "image_bad_encoding", "image_out_of_order", "image_truncated")

    def test_imu_counts(self):
        d = self.out.dropped
        self.assertEqual(d.get("imu_not_finite"), self.injected("imu_nan", "samples") +
                         self.injected("imu_inf", "samples"))
        self.assertEqual(d.get("imu_duplicate_time"), self.injected("imu_duplicate", "samples"))
        self.assertEqual(d.get("imu_backwards_time"), self.injected("imu_backwards", "samples"))
        self.assertEqual(d.get("imu_saturated_kept"), self.injected("imu_saturated", "samples"))

    def test_image_counts(self):
        d = self.out.dropped
        self.assertEqual(d.get("image_wrong_size"), self.injected("image_wrong_size", "images"))
        self.assertEqual(d.get("image_bad_encoding"), self.injected("image_bad_encoding", "images"))
        self.assertEqual(d.get("image_out_of_order"), self.injected("image_out_of_order", "swapped_pairs"))
        self.assertEqual(d.get("image_truncated"), self.injected("image_truncated", "images"))
        # The unsupported encodings are named in the log, one line each.
        self.assertEqual(len(self.out.lines_with("unsupported image encoding 'fancy42'")), 1)

    def test_nothing_else_lost(self):
        expected = {"imu_not_finite", "imu_duplicate_time", "imu_backwards_time", "imu_saturated_kept",
                    "image_wrong_size", "image_bad_encoding", "image_out_of_order", "image_truncated"}
        self.assertEqual(set(self.out.dropped) - expected, set(), self.out.dropped)
        self.assertEqual(self.out.summary["resets"], 0, self.out.summary["reset_reasons"])


class ImuShortGap(FaultRun):
    BASE, FAULTS = "noev12", ("imu_gap_short",)

    def test_gap_bridged_without_reset(self):
        self.assertEqual(self.out.dropped.get("imu_gap_bridged_kept"), 1, self.out.dropped)
        self.assertNotIn("imu_gap_reset", self.out.dropped)
        self.assertPosesAfter(self.AT + 0.5 + 2.0)


class ImuLongGap(FaultRun):
    BASE, FAULTS, AT = "noev12", ("imu_gap_long",), 2.5

    def test_reset_and_reinitialize(self):
        self.assertEqual(self.out.dropped.get("imu_gap_reset"), 1, self.out.dropped)
        reasons = self.out.summary["reset_reasons"]
        self.assertTrue(any("IMU gap of 5.0" in r for r in reasons), reasons)
        self.assertEqual(len(self.out.lines_with("reset: IMU gap")), 1)
        # The frames that waited through the gap are counted, not lost silently.
        self.assertGreater(self.out.dropped.get("image_discarded_by_reset", 0), 0)
        self.assertPosesAfter(self.AT + 5.0, at_least=5)


class ImuHalfRate(FaultRun):
    BASE, FAULTS = "noev6", ("imu_half_rate",)

    def test_runs_at_100_hz(self):
        self.assertEqual(self.out.summary["imu_samples"], 1201 - self.injected("imu_half_rate", "removed"))
        self.assertEqual(self.out.summary["resets"], 0, self.out.summary["reset_reasons"])


class ImageRgb8(FaultRun):
    BASE, FAULTS = "noev6", ("image_rgb8",)
    POSITIONAL_CONFIG = True  # `e2vins_offline C.yaml --bag B --out D` runs as --config C.yaml does

    def test_converted_and_used(self):
        self.assertEqual(self.out.dropped, {})
        self.assertEqual(self.out.summary["images"], self.injected("image_rgb8", "images"))


class ImageMono16(FaultRun):
    BASE, FAULTS = "noev6", ("image_mono16",)

    def test_converted_and_used(self):
        self.assertEqual(self.out.dropped, {})
        self.assertEqual(self.out.summary["images"], self.injected("image_mono16", "images"))


class ImageMissing(FaultRun):
    BASE, FAULTS, AT = "noev6", ("image_missing",), 2.5

    def test_runs_on(self):
        self.assertEqual(self.out.summary["images"], 121 - self.injected("image_missing", "removed"))
        self.assertPosesAfter(self.AT + 1.0 + 1.0)


class ImagesBlack(FaultRun):
    """Three seconds of black frames: too few tracks, reset, re-initialize."""
    BASE, FAULTS, AT = "noev12", ("image_black",), 4.0

    def test_reset_once_with_reason(self):
        reasons = self.out.summary["reset_reasons"]
        self.assertGreaterEqual(self.out.summary["resets"], 1)
        self.assertTrue(any("too few tracked features" in r for r in reasons), reasons)
        # Logged once per reset, with the reason.
        self.assertEqual(len(self.out.lines_with("reset: ")), self.out.summary["resets"])

    def test_reinitialized_after_black(self):
        self.assertPosesAfter(self.AT + 3.0, at_least=10)
        black = [t for t in self.out.pose_times() if self.AT + 0.5 < t - self.t0 < self.AT + 3.0]
        self.assertEqual(black, [], "poses published while the frames were black")


class ImuFault(FaultRun):
    """An IMU fault that vision contradicts: it must be detected (a reset,
    counted in summary.json, logged once with its reason) while the fault
    lasts, then the estimator re-initializes and the trajectory after the
    fault has the true scale. Never a silent divergence. Subclasses set
    LASTS (s) and REASONS (the first reset names one of them)."""
    LASTS, REASONS = 1.0, ()

    def test_detected_with_reason(self):
        reasons = self.out.summary["reset_reasons"]
        self.assertGreaterEqual(self.out.summary["resets"], 1, "fault not detected")
        self.assertEqual(self.out.summary["resets"], len(reasons))
        self.assertTrue(any(r in reasons[0] for r in self.REASONS), reasons)
        self.assertEqual(len(self.out.lines_with("reset: ")), self.out.summary["resets"])

    def test_detected_while_the_fault_lasts(self):
        # The first reset shows as the first gap in the poses: not before
        # the fault (clean data), not after it (the divergence went unseen).
        times = self.out.pose_times()
        gap = next((a for a, b in zip(times, times[1:]) if b - a > 0.5), None)
        self.assertIsNotNone(gap, "no gap in the poses: no reset")
        self.assertGreaterEqual(gap - self.t0, self.AT - 0.2)
        self.assertLess(gap - self.t0, self.AT + self.LASTS)

    def test_reinitialized_with_true_scale(self):
        self.assertPosesAfter(self.AT + self.LASTS + 2.0, at_least=8)
        truth = ru.read_tum(os.path.join(self.base_dir, "groundtruth.txt"))
        ratio = ru.distance_ratio(self.out.trajectory, truth, self.t0 + self.AT + self.LASTS, float("inf"))
        self.assertLess(abs(ratio - 1.0), 0.3, "after the fault the path is %.2fx the truth" % ratio)


class ImuGyroGlitch(ImuFault):
    """One second of gyroscope 5 rad/s off."""
    BASE, FAULTS, AT = "noev12", ("imu_gyro_glitch",), 4.0
    REASONS = ("IMU contradicts vision", "jump")


class ImuAccGlitch(ImuFault):
    """One second of accelerometer 40 m/s^2 off: the states follow the IMU
    without jumping (the scale then ran away to ~10x, undetected), but the
    features stop fitting them."""
    BASE, FAULTS, AT = "noev12", ("imu_acc_glitch",), 4.0
    REASONS = ("IMU contradicts vision",)


class ImuGyroBiasOutOfRange(ImuFault):
    """The gyroscope bias drifts to 1.5 rad/s over 5 s, then recovers. With a
    bias random walk loose enough for the estimate to follow it (gyr_w 0.05),
    the estimate leaves the 1 rad/s range: reset as bias out of range."""
    BASE, FAULTS, AT, LASTS = "noev12", ("imu_gyro_drift",), 2.5, 5.0
    CONFIG = {"gyr_w": 0.05}
    REASONS = ("gyroscope bias too large",)

    def test_bias_followed_the_drift_first(self):
        # Up to the reset the estimate kept the true scale (the bias absorbed
        # the drift instead of the states diverging).
        truth = ru.read_tum(os.path.join(self.base_dir, "groundtruth.txt"))
        ratio = ru.distance_ratio(self.out.trajectory, truth, self.t0 + self.AT, self.t0 + self.AT + self.LASTS)
        self.assertLess(abs(ratio - 1.0), 0.3, "during the drift the path is %.2fx the truth" % ratio)


class EventPackets(FaultRun):
    BASE, AT = "ev6", 2.0
    FAULTS = ("events_empty", "events_outside", "events_backwards", "events_far")

    def test_counted_by_kind(self):
        d = self.out.dropped
        self.assertEqual(d.get("events_empty_packet"), self.injected("events_empty", "packets"))
        self.assertEqual(d.get("events_out_of_sensor"), self.injected("events_outside", "events"))
        self.assertEqual(d.get("events_backwards_time"), self.injected("events_backwards", "events"))
        self.assertEqual(d.get("events_far_from_imu_time"), self.injected("events_far", "packets"))
        self.assertFalse(self.out.summary["events_absent"])

    def test_frames_go_on_after_faults(self):
        # The far-future packet must not poison the buffer (then every later
        # event would count as backwards, see the exact count above) and
        # frames keep being processed after the faults.
        timing = os.path.join(WORK, type(self).__name__, "out", "timing.csv")
        rows = [l.split(",") for l in ru.read_text(timing).splitlines()[1:]]
        late = [r for r in rows if float(r[0]) - self.t0 > self.AT + 1.0]
        self.assertGreater(len(late), 10)
        self.assertEqual(self.out.summary["event_packets"], 600 + 5 + 3)


class EventTopicAbsent(FaultRun):
    BASE, FAULTS = "ev6", ("events_none",)

    def test_reported_once_and_runs_on(self):
        self.assertTrue(self.out.summary["events_absent"])
        self.assertEqual(len(self.out.lines_with("running on without events")), 1, self.out.log)
        self.assertEqual(self.out.summary["event_packets"], 0)


class LoopedBag(FaultRun):
    """The bag appended to itself: stamps jump back 6 s, the run resets once."""
    BASE, FAULTS = "noev6", ("loop",)

    def test_reset_once(self):
        self.assertEqual(self.out.summary["resets"], 1, self.out.summary["reset_reasons"])
        self.assertIn("jumped back", self.out.summary["reset_reasons"][0])
        self.assertEqual(len(self.out.lines_with("reset: ")), 1)

    def test_reinitialized_on_second_pass(self):
        times = self.out.pose_times()
        jumps = [i for i in range(1, len(times)) if times[i] < times[i - 1]]
        self.assertEqual(len(jumps), 1, "expected one jump back in the trajectory")
        first_pass, second_pass = times[:jumps[0]], times[jumps[0]:]
        self.assertGreater(len(second_pass), 0.8 * len(first_pass))
        self.assertEqual(self.out.summary["images"], 2 * 121)


if __name__ == "__main__":
    unittest.main()
