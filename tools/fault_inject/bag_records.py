"""A bag held in memory as raw records, so faults can drop, edit, insert and
reorder messages without deserializing what they do not touch."""
import io
import struct

import genpy
import rosbag


class Record:
    __slots__ = ("topic", "datatype", "data", "md5", "pytype", "t")

    def __init__(self, topic, datatype, data, md5, pytype, t):
        self.topic, self.datatype, self.data, self.md5, self.pytype, self.t = topic, datatype, data, md5, pytype, t

    def copy(self, **changes):
        r = Record(self.topic, self.datatype, self.data, self.md5, self.pytype, self.t)
        for key, value in changes.items():
            setattr(r, key, value)
        return r

    # Every message we edit starts with std_msgs/Header: seq, stamp.secs, stamp.nsecs.
    def stamp(self):
        secs, nsecs = struct.unpack_from("<II", self.data, 4)
        return secs + nsecs * 1e-9

    def with_stamp(self, t):
        secs = int(t)
        nsecs = int(round((t - secs) * 1e9))
        if nsecs >= 1000000000:
            secs, nsecs = secs + 1, nsecs - 1000000000
        data = bytearray(self.data)
        struct.pack_into("<II", data, 4, secs, nsecs)
        return self.copy(data=bytes(data))

    def message(self):
        msg = self.pytype()
        msg.deserialize(self.data)
        return msg

    def with_message(self, msg):
        buffer = io.BytesIO()
        msg.serialize(buffer)
        return self.copy(data=buffer.getvalue())


def read(path):
    records = []
    with rosbag.Bag(path) as bag:
        for topic, raw, t in bag.read_messages(raw=True):
            datatype, data, md5, _, pytype = raw
            records.append(Record(topic, datatype, bytes(data), md5, pytype, t))
    return records


def write(path, records):
    # Stable sort by record time: inserted messages stay right after their source.
    ordered = sorted(records, key=lambda r: r.t.to_nsec())
    with rosbag.Bag(path, "w") as bag:
        for r in ordered:
            bag.write(r.topic, (r.datatype, r.data, r.md5, None, r.pytype), t=r.t, raw=True)


def topics_by_type(records):
    found = {}
    for r in records:
        found.setdefault(r.datatype, [])
        if r.topic not in found[r.datatype]:
            found[r.datatype].append(r.topic)
    return found


def duration(seconds):
    return genpy.Duration.from_sec(seconds)
