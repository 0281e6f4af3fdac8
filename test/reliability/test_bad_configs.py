#!/usr/bin/python3
"""Invalid configs (issue 8): the offline runner and the three nodes each stop
with a non-zero exit and one line naming the key and the file, before they
subscribe to anything. Runs under test/ros/private_master.py (ROS_MASTER_URI
points at a private master); every process started here is stopped by PID."""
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

    def test_good_config_does_subscribe(self):
        """Control for the check above: with a valid config the node subscribes."""
        node_name = "/reliability_good_tracker"
        proc = subprocess.Popen([os.path.join(NODE_DIR, "feature_tracker_node"), "__name:=" + node_name[1:],
                                 "_config_file:=" + self.good], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.time() + 20
            while not subscribers(node_name) and time.time() < deadline and proc.poll() is None:
                time.sleep(0.2)
            self.assertIsNone(proc.poll(), "the node exited on a valid config")
            self.assertIn("/DAVIS346_left/image", subscribers(node_name))
        finally:
            proc.terminate()  # by PID
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def test_node_without_config_file_param(self):
        for node in NODES:
            with self.subTest(node=node):
                code, lines = self.run_process([os.path.join(NODE_DIR, node), "__name:=reliability_noparam"])
                self.assertNotEqual(code, 0)
                self.assertTrue(any("config_file" in l for l in lines), lines)


if __name__ == "__main__":
    unittest.main()
