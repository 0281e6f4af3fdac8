#!/usr/bin/python3
"""A looped bag played into feature_tracker_node and event_frontend_node:
both must start over when the stamps jump back and keep
publishing on the second pass, instead of refusing every message until the
old time is passed again. Runs under test/ros/private_master.py; every
process started here is stopped by PID."""
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest
import xmlrpc.client

import rospy
from sensor_msgs.msg import Image, PointCloud

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reliability_util as ru  # noqa: E402

NODE_DIR = os.environ.get("E2VINS_NODE_DIR", "")
NODES = {"feature_tracker_node": ("rel_tracker", "/DAVIS346_left/image"),
         "event_frontend_node": ("rel_events", "/DAVIS346_left/events")}


def subscribed(node_name, topic):
    with xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]) as master:
        _, _, state = master.getSystemState("/test")
    return any(t == topic and "/" + node_name in nodes for t, nodes in state[1])


def stop(proc):
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


class LoopedBagIntoNodes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="e2vins_rel_nodes_")
        base = ru.base_sequence("ev6")
        cls.bag, cls.manifest = ru.inject(base, cls.work, ["loop"])
        config = ru.config_with(base, os.path.join(cls.work, "config"), output_path='"%s/out"' % cls.work)
        cls.stamps = {"features": [], "dynamicity": []}
        rospy.init_node("reliability_probe", anonymous=True, disable_signals=True)
        rospy.Subscriber("/rel_tracker/feature", PointCloud,
                         lambda m: cls.stamps["features"].append(m.header.stamp.to_sec()), queue_size=1000)
        rospy.Subscriber("/rel_events/dynamicity", Image,
                         lambda m: cls.stamps["dynamicity"].append(m.header.stamp.to_sec()), queue_size=1000)
        procs = []
        try:
            for exe, (name, topic) in NODES.items():
                log = open(os.path.join(cls.work, name + ".log"), "w")
                procs.append(subprocess.Popen([os.path.join(NODE_DIR, exe), "__name:=" + name,
                                               "_config_file:=" + config],
                                              stdout=subprocess.DEVNULL, stderr=log))
                log.close()
            deadline = time.time() + 30
            while not all(subscribed(n, t) for n, t in NODES.values()) and time.time() < deadline:
                time.sleep(0.2)
            time.sleep(1.0)  # let our own subscriptions connect to the node publishers
            subprocess.run(["/usr/bin/rosbag", "play", "-q", cls.bag], check=True, timeout=120,
                           stdout=subprocess.DEVNULL)
            time.sleep(2.0)
        finally:
            for proc in procs:
                stop(proc)
        cls.logs = [ru.read_text(os.path.join(cls.work, name + ".log")) for name, _ in NODES.values()]
        shutil.rmtree(cls.work, ignore_errors=True)

    def passes(self, stamps):
        jumps = [i for i in range(1, len(stamps)) if stamps[i] < stamps[i - 1] - 1.0]
        self.assertEqual(len(jumps), 1, "expected one jump back in %d stamps" % len(stamps))
        return stamps[:jumps[0]], stamps[jumps[0]:]

    def test_tracker_keeps_publishing(self):
        first, second = self.passes(self.stamps["features"])
        self.assertGreater(len(first), 20)
        self.assertGreater(len(second), 0.8 * len(first), "second pass: %d of %d" % (len(second), len(first)))
        self.assertIn("jumped back", self.logs[0])

    def test_event_frontend_keeps_publishing(self):
        first, second = self.passes(self.stamps["dynamicity"])
        self.assertGreater(len(first), 20)
        self.assertGreater(len(second), 0.8 * len(first), "second pass: %d of %d" % (len(second), len(first)))
        self.assertIn("jumped back", self.logs[1])


if __name__ == "__main__":
    unittest.main()
