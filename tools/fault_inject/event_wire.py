"""Reads and writes the ROS 1 wire format of the EventArray messages
(dvs_msgs, dv_ros_msgs, prophesee_event_msgs share it): header, height,
width, then events of 13 bytes (uint16 x, uint16 y, time ts, uint8 polarity).
Only the standard library: the fault tool runs on Debian's python3."""
import struct

EVENT = struct.Struct("<HHIIB")


class Packet:
    def __init__(self, seq, stamp, frame_id, height, width, events):
        self.seq, self.stamp, self.frame_id = seq, stamp, frame_id
        self.height, self.width = height, width
        self.events = events  # list of [x, y, t_seconds, polarity]


def _time(secs, nsecs):
    return secs + nsecs * 1e-9


def _split(t):
    secs = int(t)
    nsecs = int(round((t - secs) * 1e9))
    if nsecs >= 1000000000:
        secs, nsecs = secs + 1, nsecs - 1000000000
    return secs, nsecs


def decode(data):
    seq, secs, nsecs, id_len = struct.unpack_from("<IIII", data, 0)
    offset = 16
    frame_id = data[offset:offset + id_len].decode("utf-8", "replace")
    offset += id_len
    height, width, count = struct.unpack_from("<III", data, offset)
    offset += 12
    if offset + count * EVENT.size > len(data):
        raise ValueError("event packet truncated: %d events announced, %d bytes" % (count, len(data)))
    events = [[x, y, _time(s, n), p] for x, y, s, n, p in
              EVENT.iter_unpack(data[offset:offset + count * EVENT.size])]
    return Packet(seq, _time(secs, nsecs), frame_id, height, width, events)


def encode(packet):
    frame_id = packet.frame_id.encode("utf-8")
    parts = [struct.pack("<III", packet.seq, *_split(packet.stamp)), struct.pack("<I", len(frame_id)), frame_id,
             struct.pack("<III", packet.height, packet.width, len(packet.events))]
    parts += [EVENT.pack(x, y, *_split(t), p) for x, y, t, p in packet.events]
    return b"".join(parts)
