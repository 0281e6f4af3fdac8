#!/usr/bin/env python3
"""Rewrite a bag's EventArray topic as event_camera_msgs/EventPacket.

  to_event_packets.py IN.bag OUT.bag --topic /cam0/events [--encoding evt3|mono]
                      [--sensor-offset-us N]

Every other message is copied unchanged. Each EventArray becomes one
EventPacket holding the same events in the encoding of the current ROS
event-camera drivers, stamped with the time of its first event:

  evt3  Prophesee EVT 3.0 words; the stream state (time, row) runs on from
        packet to packet, as a camera's does. Sensor time is microseconds
        since the first event plus --sensor-offset-us (default: 4 s before
        the 24-bit counter wraps, so that a wrap happens early).
  mono  64-bit words, time in ns after the packet stamp.

A test fixture for the event_camera_msgs decoder. Needs numpy and Debian's
rosbag (run it with the repository's .venv python).
"""
import argparse
import struct
import sys

import numpy as np
import rosbag

PACKET_TYPE = "event_camera_msgs/EventPacket"
PACKET_MD5 = "8a6101b351a64529ac77bd8b71074e52"
PACKET_DEFINITION = (
    "Header header\nuint32 height\nuint32 width\nuint64 seq\nuint64 time_base\nstring encoding\n"
    "bool is_bigendian\nuint8[] events\n\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n")
EVENT_DTYPE = np.dtype([("x", "<u2"), ("y", "<u2"), ("sec", "<u4"), ("nsec", "<u4"), ("p", "u1")])


class PacketType:
    _type = PACKET_TYPE
    _md5sum = PACKET_MD5
    _full_text = PACKET_DEFINITION
    _has_header = True


def parse_event_array(data):
    """Header and events of one EventArray (dvs_msgs/dv_ros_msgs/prophesee layout)."""
    seq, sec, nsec, n = struct.unpack_from("<IIII", data, 0)
    at = 16
    frame_id = data[at:at + n].decode()
    at += n
    height, width, count = struct.unpack_from("<III", data, at)
    at += 12
    events = np.frombuffer(data, dtype=EVENT_DTYPE, count=count, offset=at)
    return seq, frame_id, height, width, events


def serialize_packet(header_seq, stamp_ns, frame_id, height, width, seq, encoding, payload):
    fid = frame_id.encode()
    enc = encoding.encode()
    return b"".join([
        struct.pack("<III", header_seq, stamp_ns // 1000000000, stamp_ns % 1000000000),
        struct.pack("<I", len(fid)), fid,
        struct.pack("<IIQQ", height, width, seq, 0),
        struct.pack("<I", len(enc)), enc,
        struct.pack("<B", 0),
        struct.pack("<I", len(payload)), payload])


class Evt3Writer:
    """EVT 3.0 words for time-ordered events, the state carried across packets."""

    def __init__(self):
        self.high = -1
        self.low = -1
        self.y = -1

    def encode(self, us, x, y, p):
        counter = us & 0xFFFFFF
        high = counter >> 12
        low = counter & 0xFFF
        prev_high = np.concatenate([[self.high], high[:-1]])
        prev_low = np.concatenate([[self.low], low[:-1]])
        prev_y = np.concatenate([[self.y], y[:-1]])
        new_high = high != prev_high
        new_low = (low != prev_low) | new_high
        new_y = y != prev_y
        words = np.zeros((len(us), 4), dtype="<u2")
        keep = np.zeros((len(us), 4), dtype=bool)
        words[:, 0] = 0x8000 | high
        keep[:, 0] = new_high
        words[:, 1] = 0x6000 | low
        keep[:, 1] = new_low
        words[:, 2] = y & 0x7FF
        keep[:, 2] = new_y
        words[:, 3] = 0x2000 | (p.astype("<u2") << 11) | (x & 0x7FF)
        keep[:, 3] = True
        if len(us):
            self.high, self.low, self.y = int(high[-1]), int(low[-1]), int(y[-1])
        return words[keep].tobytes()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--topic", required=True, help="the EventArray topic to rewrite")
    ap.add_argument("--encoding", choices=["evt3", "mono"], default="evt3")
    ap.add_argument("--sensor-offset-us", type=int, default=(1 << 24) - 4000000)
    args = ap.parse_args()

    writer = Evt3Writer()
    first_ns = None
    packets = 0
    with rosbag.Bag(args.input) as bag_in, rosbag.Bag(args.output, "w") as bag_out:
        for topic, msg, t in bag_in.read_messages(raw=True):
            if topic != args.topic:
                bag_out.write(topic, msg, t, raw=True)
                continue
            datatype, data, _md5 = msg[0], msg[1], msg[2]
            if not datatype.endswith("/EventArray"):
                sys.exit("to_event_packets.py: %s is %s, not an EventArray" % (topic, datatype))
            header_seq, frame_id, height, width, events = parse_event_array(data)
            if len(events) == 0:
                continue
            ns = events["sec"].astype(np.int64) * 1000000000 + events["nsec"].astype(np.int64)
            if first_ns is None:
                first_ns = int(ns[0])
            if args.encoding == "evt3":
                us = (ns - first_ns + 500) // 1000 + args.sensor_offset_us
                # The stamp is the host time of the packet's first event.
                stamp_ns = first_ns + (int(us[0]) - args.sensor_offset_us) * 1000
                payload = writer.encode(us, events["x"], events["y"], events["p"])
            else:
                stamp_ns = int(ns.min())
                word = ((events["p"].astype(np.uint64) << np.uint64(63)) |
                        (events["y"].astype(np.uint64) << np.uint64(48)) |
                        (events["x"].astype(np.uint64) << np.uint64(32)) |
                        (ns - stamp_ns).astype(np.uint64))
                payload = word.astype("<u8").tobytes()
            raw = serialize_packet(header_seq, stamp_ns, frame_id, height, width, packets, args.encoding, payload)
            bag_out.write(topic, (PACKET_TYPE, raw, PACKET_MD5, 0, PacketType), t, raw=True)
            packets += 1
    print("to_event_packets.py: %d packets on %s as %s %s" % (packets, args.topic, PACKET_TYPE, args.encoding))


if __name__ == "__main__":
    main()
