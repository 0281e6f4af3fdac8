#!/usr/bin/python3
"""Integration check of frames_to_events_node (run under private_master.py).

usage: test_frames_to_events_node.py NODE_EXE CONFIG_YAML

1. A missing config file: the node prints one line and exits non-zero.
2. With the VIODE config: publish frames of a moving bright square on
   image0_topic, expect dvs_msgs/EventArray packets on /cam0/events whose
   events lie in the frame interval and sit on the square's rows.
"""
import struct
import subprocess
import sys
import time

import rospy
from sensor_msgs.msg import Image

W, H = 752, 480


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def decode(buff):
    """Header, height, width, events (x, y, t, polarity) of the wire bytes."""
    seq, secs, nsecs, n = struct.unpack_from("<IIII", buff, 0)
    off = 16 + n
    height, width, count = struct.unpack_from("<III", buff, off)
    off += 12
    events = []
    for k in range(count):
        x, y, s, ns, p = struct.unpack_from("<HHIIB", buff, off + 13 * k)
        events.append((x, y, s + ns * 1e-9, p))
    return secs + nsecs * 1e-9, height, width, events


def main():
    node_exe, config = sys.argv[1], sys.argv[2]

    bad = subprocess.run([node_exe, "_config_file:=/nonexistent/e2vins.yaml"], capture_output=True, text=True,
                         timeout=30)
    if bad.returncode == 0:
        fail("node accepted a missing config file")
    print("bad config -> rc %d: %s" % (bad.returncode, (bad.stderr + bad.stdout).strip().splitlines()[-1]))

    node = subprocess.Popen([node_exe, "_config_file:=" + config])
    try:
        rospy.init_node("frames_to_events_probe", anonymous=True)
        packets = []

        def on_events(msg):
            packets.append((msg._connection_header.get("type"), decode(msg._buff)))

        rospy.Subscriber("/cam0/events", rospy.AnyMsg, on_events, queue_size=100)
        pub = rospy.Publisher("/cam0/image_raw", Image, queue_size=10)
        deadline = time.time() + 20
        while (pub.get_num_connections() == 0 or
               dict(rospy.get_published_topics()).get("/cam0/events") != "dvs_msgs/EventArray"):
            if time.time() > deadline or node.poll() is not None:
                fail("node did not come up (rc %s)" % node.poll())
            time.sleep(0.1)
        time.sleep(0.5)  # let our subscriber connect too
        t0 = 1600000000.0
        frames = 6
        for k in range(frames):
            img = bytearray([60]) * (W * H)
            for y in range(200, 240):
                row = y * W
                img[row + 100 + 8 * k:row + 140 + 8 * k] = bytes([230]) * 40
            msg = Image(height=H, width=W, encoding="mono8", step=W, data=bytes(img))
            msg.header.stamp = rospy.Time.from_sec(t0 + 0.05 * k)
            msg.header.frame_id = "cam0"
            pub.publish(msg)
            time.sleep(0.2)
        # An out-of-order frame is dropped, not fatal.
        msg.header.stamp = rospy.Time.from_sec(t0)
        pub.publish(msg)
        deadline = time.time() + 10
        while len(packets) < 25 and time.time() < deadline:
            time.sleep(0.1)
        if node.poll() is not None:
            fail("node died (rc %d)" % node.returncode)
        if len(packets) != 25:
            fail("expected 25 packets (5 intervals x 10 ms), got %d" % len(packets))
        total = on = inside = 0
        for kind, (stamp, height, width, events) in packets:
            if kind != "dvs_msgs/EventArray" or (height, width) != (H, W):
                fail("bad packet: %s %dx%d" % (kind, width, height))
            for x, y, t, p in events:
                if not t0 < t <= t0 + 0.05 * (frames - 1) + 1e-6:
                    fail("event time %.9f outside the frames" % t)
                if 200 <= y < 240 and 100 <= x < 180:  # the square's path
                    inside += 1
                    on += p
            if events and abs(stamp - events[-1][2]) > 1e-6:
                fail("packet stamp %.9f is not its last event time %.9f" % (stamp, events[-1][2]))
            total += len(events)
        # Elsewhere only shot and leak noise, well below one event per pixel.
        noise_density = (total - inside) / (W * H - 40 * 80)
        print("packets %d, events %d, on the square's path %d (ON %.3f), noise %.3f per pixel" %
              (len(packets), total, inside, on / max(inside, 1), noise_density))
        # Each step uncovers and covers 8x40 px, ~6 events each at threshold 0.2.
        if inside < 5 * 2 * 8 * 40 * 4:
            fail("too few events on the square's path: %d" % inside)
        if noise_density > 0.2:
            fail("too many events off the moving square: %.3f per pixel" % noise_density)
        if abs(on / inside - 0.5) > 0.1:
            fail("ON fraction %.3f on the square's path, expected about 0.5" % (on / inside))
        print("OK")
    finally:
        node.terminate()
        node.wait(timeout=10)


if __name__ == "__main__":
    main()
