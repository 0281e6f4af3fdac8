#!/usr/bin/python3
"""Invalid configs: the offline runner and the three nodes each stop
with a non-zero exit and one line naming the key and the file, before they
subscribe to anything. Also how VINS-Fusion users start them: the config as
the one plain argument (`rosrun e2vins e2vins_estimator_node config.yaml`),
a config named twice refused in one line, and an output_path that cannot be
written replaced by a fallback folder with one warning. Runs under
test/ros/private_master.py (ROS_MASTER_URI points at a private master); every
process started here is stopped by PID."""
import os
import re
import shutil
import subprocess
import tempfile
import time
import unittest
import xmlrpc.client

SOURCE = os.environ.get("E2VINS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
NODE_DIR = os.environ.get("E2VINS_NODE_DIR", "")
OFFLINE = os.environ.get("E2VINS_OFFLINE", "")
NODES = ["feature_tracker_node", "event_frontend_node", "e2vins_estimator_node"]
BASE_CONFIG = os.path.join(SOURCE, "config", "ecmd", "ecmd_left_mono_imu.yaml")
CALIBRATION = os.path.join(SOURCE, "config", "ecmd", "davis346_left.yaml")


def replace_key(text, key, value):
    """The config text with key's line replaced (value None: removed)."""
    pattern = re.compile(r"^%s:.*$" % re.escape(key), re.M)
    if not pattern.search(text):
        raise AssertionError("base config has no key %s" % key)
    return pattern.sub("" if value is None else "%s: %s" % (key, value), text)


# name -> (key the error must name, key, replacement value or None to remove)
BAD = {
    "missing_key": ("image_width", None),
    "wrong_type": ("image_width", '"wide"'),
    "bad_range": ("event_window", "-0.5"),
    "missing_calibration": ("cam0_calib", '"no_such_camera.yaml"'),
}


def subscribers(node_name):
    """Topics the master lists node_name as subscribed to."""
    with xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]) as master:
        code, _, state = master.getSystemState("/test")
    return [topic for topic, nodes in state[1] if node_name in nodes]


class BadConfigs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="e2vins_badcfg_")
        shutil.copy(CALIBRATION, cls.dir)
        with open(BASE_CONFIG) as f:
            base = f.read()
        base = replace_key(base, "output_path", '"%s/out"' % cls.dir)
        cls.configs = {}
        for name, (key, value) in BAD.items():
            path = os.path.join(cls.dir, name + ".yaml")
            with open(path, "w") as f:
                f.write(replace_key(base, key, value))
            cls.configs[name] = (path, key)
        cls.good = os.path.join(cls.dir, "good.yaml")
        with open(cls.good, "w") as f:
            f.write(base)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def run_process(self, argv):
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        try:
            output, _ = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()  # our own child, by its PID
            output, _ = proc.communicate()
            self.fail("%s did not exit on a bad config:\n%s" % (argv[0], output))
        return proc.returncode, output.splitlines()

    def check_error(self, what, code, lines, path, key):
        self.assertNotEqual(code, 0, "%s exited 0:\n%s" % (what, "\n".join(lines)))
        naming = [l for l in lines if path in l and key in l]
        self.assertEqual(len(naming), 1, "%s: expected one line naming %s and %s, got:\n%s" %
                         (what, key, path, "\n".join(lines)))

    def test_offline_runner(self):
        for name, (path, key) in self.configs.items():
            with self.subTest(config=name):
                code, lines = self.run_process([OFFLINE, "--config", path, "--bag", "/nonexistent.bag",
                                                "--out", os.path.join(self.dir, "offline_out")])
                self.check_error("e2vins_offline", code, lines, path, key)
                # The config is checked before the bag is even opened.
                self.assertFalse(any("nonexistent.bag" in l for l in lines), lines)

    def test_nodes(self):
        for node in NODES:
            for name, (path, key) in self.configs.items():
                with self.subTest(node=node, config=name):
                    node_name = "/reliability_%s_%s" % (node, name)
                    code, lines = self.run_process([os.path.join(NODE_DIR, node), "__name:=" + node_name[1:],
                                                    "_config_file:=" + path])
                    self.check_error(node, code, lines, path, key)
                    self.assertEqual(subscribers(node_name), [], "%s subscribed before failing" % node)

    def start_node(self, argv, env=None):
        """A node that should keep running: (process, path of its output), or fails the test."""
        log = tempfile.NamedTemporaryFile(prefix="node_", suffix=".log", dir=self.dir, delete=False)
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env)
        log.close()
        self.addCleanup(self.stop, proc)
        return proc, log.name

    @staticmethod
    def stop(proc):
        if proc.poll() is None:
            proc.terminate()  # by PID
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()

    def wait_subscribed(self, proc, node_name, topic, log):
        deadline = time.time() + 20
        while topic not in subscribers(node_name) and time.time() < deadline and proc.poll() is None:
            time.sleep(0.2)
        with open(log) as f:
            output = f.read()
        self.assertIsNone(proc.poll(), "%s exited on a valid config:\n%s" % (node_name, output))
        self.assertIn(topic, subscribers(node_name), output)

    def test_good_config_does_subscribe(self):
        """Control for the check above: with a valid config the node subscribes."""
        node_name = "/reliability_good_tracker"
        proc, log = self.start_node([os.path.join(NODE_DIR, "feature_tracker_node"), "__name:=" + node_name[1:],
                                     "_config_file:=" + self.good])
        self.wait_subscribed(proc, node_name, "/DAVIS346_left/image", log)

    def test_nodes_take_the_config_as_plain_argument(self):
        """`rosrun e2vins <node> config.yaml`, as VINS-Fusion's `rosrun vins vins_node config.yaml`."""
        topics = {"feature_tracker_node": "/DAVIS346_left/image", "event_frontend_node": "/DAVIS346_left/imu",
                  "e2vins_estimator_node": "/DAVIS346_left/imu"}
        for node in NODES:
            with self.subTest(node=node, config="good"):
                node_name = "/reliability_plain_%s" % node
                proc, log = self.start_node([os.path.join(NODE_DIR, node), self.good, "__name:=" + node_name[1:]])
                self.wait_subscribed(proc, node_name, topics[node], log)
                self.stop(proc)
            path, key = self.configs["wrong_type"]
            with self.subTest(node=node, config="wrong_type"):
                node_name = "/reliability_plain_bad_%s" % node
                code, lines = self.run_process([os.path.join(NODE_DIR, node), path, "__name:=" + node_name[1:]])
                self.check_error(node, code, lines, path, key)
                self.assertEqual(subscribers(node_name), [], "%s subscribed before failing" % node)

    def test_node_config_given_twice_is_refused(self):
        other = os.path.join(self.dir, "other.yaml")
        shutil.copy(self.good, other)
        for node in NODES:
            with self.subTest(node=node, how="argument and _config_file"):
                node_name = "/reliability_twice_%s" % node
                code, lines = self.run_process([os.path.join(NODE_DIR, node), self.good, "_config_file:=" + other,
                                                "__name:=" + node_name[1:]])
                self.assertNotEqual(code, 0, lines)
                naming = [l for l in lines if self.good in l and other in l]
                self.assertEqual(len(naming), 1, lines)
                self.assertEqual(subscribers(node_name), [])
            with self.subTest(node=node, how="two arguments"):
                code, lines = self.run_process([os.path.join(NODE_DIR, node), self.good, other,
                                                "__name:=reliability_two_args"])
                self.assertNotEqual(code, 0, lines)
                self.assertEqual(len([l for l in lines if self.good in l and other in l]), 1, lines)

    def test_estimator_writes_to_a_fallback_when_output_path_is_unwritable(self):
        """VINS-Fusion's configs name /home/<someone>/output/: the node runs on and says where it writes."""
        unwritable = "/dev/null/e2vins_output"  # under a file: not even root can create it
        with open(self.good) as f:
            text = replace_key(f.read(), "output_path", '"%s"' % unwritable)
        config = os.path.join(self.dir, "unwritable_output.yaml")
        with open(config, "w") as f:
            f.write(text)
        ros_home = os.path.join(self.dir, "ros_home")
        fallback = os.path.join(ros_home, "e2vins_output")
        env = dict(os.environ, ROS_HOME=ros_home)
        node_name = "/reliability_fallback_estimator"
        proc, log = self.start_node([os.path.join(NODE_DIR, "e2vins_estimator_node"), config,
                                     "__name:=" + node_name[1:]], env=env)
        self.wait_subscribed(proc, node_name, "/DAVIS346_left/imu", log)
        with open(log) as f:
            lines = f.read().splitlines()
        warning = [l for l in lines if unwritable in l and fallback in l]
        self.assertEqual(len(warning), 1, lines)
        self.assertIn("WARN", warning[0])
        for name in ("trajectory_tum.txt", "vio.csv", "timing.csv", "weights.csv"):
            self.assertTrue(os.path.isfile(os.path.join(fallback, name)), name)

    def test_offline_runner_takes_the_config_as_plain_argument(self):
        for name, (path, key) in self.configs.items():
            with self.subTest(config=name):
                code, lines = self.run_process([OFFLINE, path, "--bag", "/nonexistent.bag",
                                                "--out", os.path.join(self.dir, "offline_out")])
                # the plain argument is the config that is read (and refused)
                self.check_error("e2vins_offline", code, lines, path, key)

    def test_offline_runner_config_given_twice_is_refused(self):
        other = os.path.join(self.dir, "other_offline.yaml")
        shutil.copy(self.good, other)
        out = os.path.join(self.dir, "offline_twice")
        for argv in ([self.good, "--config", other], ["--config", other, self.good], [self.good, other]):
            with self.subTest(argv=argv):
                code, lines = self.run_process([OFFLINE] + argv + ["--bag", "/nonexistent.bag", "--out", out])
                self.assertEqual(code, 2, lines)
                self.assertEqual(len([l for l in lines if self.good in l and other in l]), 1, lines)
                self.assertTrue(lines[0].startswith("e2vins_offline: "), lines)
        # the same file twice, even spelled differently, is no conflict: the run gets to the bag
        code, lines = self.run_process([OFFLINE, self.good, "--config", os.path.join(self.dir, ".", "good.yaml"),
                                        "--bag", "/nonexistent.bag", "--out", out])
        self.assertEqual(code, 1, lines)
        self.assertTrue(any("nonexistent.bag" in l for l in lines), lines)

    def test_offline_runner_unwritable_out_stays_an_error(self):
        """--out is typed by the user: no fallback there."""
        import rosbag  # Debian's python3
        bag = os.path.join(self.dir, "empty.bag")
        rosbag.Bag(bag, "w").close()
        out = "/dev/null/offline_out"
        code, lines = self.run_process([OFFLINE, self.good, "--bag", bag, "--out", out])
        self.assertEqual(code, 1, lines)
        self.assertEqual(len([l for l in lines if out in l]), 1, lines)

    def test_node_without_config_file_param(self):
        for node in NODES:
            with self.subTest(node=node):
                code, lines = self.run_process([os.path.join(NODE_DIR, node), "__name:=reliability_noparam"])
                self.assertNotEqual(code, 0)
                self.assertTrue(any("config_file" in l for l in lines), lines)


if __name__ == "__main__":
    unittest.main()
