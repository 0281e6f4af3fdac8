"""The faults the reliability tests feed the offline runner. Each fault takes
the record list and a context (topics, fault time) and returns the new list
plus what it injected, so a test can compare summary.json with the manifest.
Times are header stamps; `at` is seconds after the first IMU stamp."""
import math

import event_wire

# Where each kind of injection starts, relative to ctx.at, so that faults
# combined in one bag never touch the same message.
IMU_NAN_OFFSET, IMU_INF_OFFSET, IMU_DUP_OFFSET, IMU_BACK_OFFSET, IMU_SAT_OFFSET = 0.0, 0.1, 0.2, 0.3, 0.4
SATURATION = 160.0  # m/s^2, the admission's limit: a clipped accelerometer reads exactly this


class Context:
    def __init__(self, imu_topic, image_topic, event_topic, t0, at):
        self.imu_topic, self.image_topic, self.event_topic = imu_topic, image_topic, event_topic
        self.t0, self.at = t0, at

    def rel(self, record):
        return record.stamp() - self.t0


def _edit_first(records, ctx, topic, start, count, edit):
    """Applies edit(record) -> list of records to the first `count` messages of
    topic stamped at or after ctx.at + start; returns (records, edited)."""
    out, edited = [], 0
    for r in records:
        if r.topic == topic and edited < count and ctx.rel(r) >= ctx.at + start:
            out.extend(edit(r))
            edited += 1
        else:
            out.append(r)
    return out, edited


# ------------------------------------------------------------------- IMU


def _imu_gap(length):
    def fault(records, ctx):
        out = [r for r in records if not (r.topic == ctx.imu_topic and ctx.at <= ctx.rel(r) < ctx.at + length)]
        return out, {"removed": len(records) - len(out), "gap_s": length}
    return fault


def _imu_value(offset, field, axis, value):
    def edit(r):
        msg = r.message()
        setattr(getattr(msg, field), axis, value)
        return [r.with_message(msg)]

    def fault(records, ctx):
        out, n = _edit_first(records, ctx, ctx.imu_topic, offset, 5 if not math.isfinite(value) else 3, edit)
        return out, {"samples": n}
    return fault


def imu_duplicate(records, ctx):
    out, n = _edit_first(records, ctx, ctx.imu_topic, IMU_DUP_OFFSET, 5, lambda r: [r, r.copy()])
    return out, {"samples": n}


def imu_backwards(records, ctx):
    out, n = _edit_first(records, ctx, ctx.imu_topic, IMU_BACK_OFFSET, 5,
                         lambda r: [r, r.with_stamp(r.stamp() - 0.02)])
    return out, {"samples": n}


def imu_saturated(records, ctx):
    def edit(r):
        msg = r.message()
        msg.linear_acceleration.x = math.copysign(SATURATION, msg.linear_acceleration.x or 1.0)
        return [r.with_message(msg)]
    out, n = _edit_first(records, ctx, ctx.imu_topic, IMU_SAT_OFFSET, 3, edit)
    return out, {"samples": n}


def _imu_offset(field, axis, offset, length):
    """Adds a constant to one axis for `length` seconds (a sensor glitch):
    the estimator must notice (bias out of range or a jump) and recover."""
    def fault(records, ctx):
        out, n = [], 0
        for r in records:
            if r.topic == ctx.imu_topic and ctx.at <= ctx.rel(r) < ctx.at + length:
                msg = r.message()
                vector = getattr(msg, field)
                setattr(vector, axis, getattr(vector, axis) + offset)
                r = r.with_message(msg)
                n += 1
            out.append(r)
        return out, {"samples": n, "offset": offset, "to_s": ctx.at + length}
    return fault


def _imu_ramp(field, axis, peak, length):
    """Adds an offset growing linearly from 0 to `peak` over `length` seconds,
    then gone (a drifting bias, e.g. thermal, until the sensor recovers)."""
    def fault(records, ctx):
        out, n = [], 0
        for r in records:
            rel = ctx.rel(r) - ctx.at
            if r.topic == ctx.imu_topic and 0.0 <= rel < length:
                msg = r.message()
                vector = getattr(msg, field)
                setattr(vector, axis, getattr(vector, axis) + peak * rel / length)
                r = r.with_message(msg)
                n += 1
            out.append(r)
        return out, {"samples": n, "peak": peak, "to_s": ctx.at + length}
    return fault


def imu_half_rate(records, ctx):
    out, index, removed = [], 0, 0
    for r in records:
        if r.topic == ctx.imu_topic:
            index += 1
            if index % 2 == 0:
                removed += 1
                continue
        out.append(r)
    return out, {"removed": removed}


# ----------------------------------------------------------------- images


def _convert_all(convert):
    def fault(records, ctx):
        out, n = [], 0
        for r in records:
            if r.topic == ctx.image_topic:
                msg = r.message()
                convert(msg)
                r = r.with_message(msg)
                n += 1
            out.append(r)
        return out, {"images": n}
    return fault


def _channel(msg, index):
    """One channel of a bgr8/rgb8 image (or the image itself when mono8)."""
    if msg.encoding == "mono8":
        return bytes(msg.data)
    if msg.encoding not in ("bgr8", "rgb8"):
        raise ValueError("cannot convert from encoding %s" % msg.encoding)
    rows = [msg.data[y * msg.step:y * msg.step + 3 * msg.width] for y in range(msg.height)]
    return b"".join(row[index::3] for row in rows)


def to_mono8(msg):
    msg.data, msg.encoding, msg.step = _channel(msg, 1), "mono8", msg.width


def to_mono16(msg):
    gray = _channel(msg, 1)
    wide = bytearray(2 * len(gray))
    wide[0::2], wide[1::2] = gray, gray  # little endian: value = g * 257
    msg.data, msg.encoding, msg.step, msg.is_bigendian = bytes(wide), "mono16", 2 * msg.width, 0


def to_rgb8(msg):
    if msg.encoding != "bgr8":
        raise ValueError("cannot convert from encoding %s" % msg.encoding)
    data = bytearray(msg.data)
    data[0::3], data[2::3] = msg.data[2::3], msg.data[0::3]
    msg.data, msg.encoding = bytes(data), "rgb8"


def image_wrong_size(records, ctx):
    def edit(r):
        msg = r.message()
        bpp = msg.step // msg.width
        w, h = msg.width - 26, msg.height - 20
        msg.data = b"".join(msg.data[y * msg.step:y * msg.step + w * bpp] for y in range(h))
        msg.width, msg.height, msg.step = w, h, w * bpp
        return [r.with_message(msg)]
    out, n = _edit_first(records, ctx, ctx.image_topic, 0.0, 3, edit)
    return out, {"images": n}


def image_bad_encoding(records, ctx):
    names = ["yuv422", "yuv422", "fancy42"]
    used = []

    def edit(r):
        msg = r.message()
        encoding = names[len(used)]
        used.append(encoding)
        msg.encoding = encoding
        if encoding == "yuv422":  # 2 bytes per pixel, a real but unsupported format
            msg.step = 2 * msg.width
            msg.data = bytes(msg.data[:msg.step * msg.height])
        return [r.with_message(msg)]
    out, n = _edit_first(records, ctx, ctx.image_topic, 0.5, len(names), edit)
    return out, {"images": n, "encodings": used}


def image_truncated(records, ctx):
    """Two frames whose data is shorter than step x height."""
    def edit(r):
        msg = r.message()
        msg.data = bytes(msg.data[:len(msg.data) // 2])
        return [r.with_message(msg)]
    out, n = _edit_first(records, ctx, ctx.image_topic, 1.8, 2, edit)
    return out, {"images": n}


def image_out_of_order(records, ctx):
    """Swaps the stamps of three pairs of consecutive frames (record order kept)."""
    images = [i for i, r in enumerate(records) if r.topic == ctx.image_topic]
    out = list(records)
    swapped = 0
    k = next((j for j, i in enumerate(images) if ctx.rel(records[i]) >= ctx.at + 1.0), None)
    while k is not None and swapped < 3 and k + 1 < len(images):
        a, b = images[k], images[k + 1]
        ta, tb = records[a].stamp(), records[b].stamp()
        out[a], out[b] = records[a].with_stamp(tb), records[b].with_stamp(ta)
        swapped += 1
        k += 6
    return out, {"swapped_pairs": swapped}


def image_missing(records, ctx):
    """Removes one second of frames and every 7th frame elsewhere."""
    out, index, removed = [], 0, 0
    for r in records:
        if r.topic == ctx.image_topic:
            index += 1
            rel = ctx.rel(r)
            if ctx.at <= rel < ctx.at + 1.0 or index % 7 == 0:
                removed += 1
                continue
        out.append(r)
    return out, {"removed": removed}


def image_black(records, ctx):
    """Three seconds of constant black frames: nothing to track."""
    out, n = [], 0
    for r in records:
        if r.topic == ctx.image_topic and ctx.at <= ctx.rel(r) < ctx.at + 3.0:
            msg = r.message()
            msg.data = bytes(len(msg.data))
            r = r.with_message(msg)
            n += 1
        out.append(r)
    return out, {"images": n, "from_s": ctx.at, "to_s": ctx.at + 3.0}


# ----------------------------------------------------------------- events


def _edit_packets(records, ctx, start, count, edit):
    out, n, total = [], 0, 0
    for r in records:
        if r.topic == ctx.event_topic and n < count and ctx.rel(r) >= ctx.at + start:
            packet = event_wire.decode(r.data)
            if len(packet.events) > 200:
                total += edit(packet)
                r = r.copy(data=event_wire.encode(packet))
                n += 1
        out.append(r)
    return out, n, total


def events_empty(records, ctx):
    out, n = [], 0
    for r in records:
        out.append(r)
        if r.topic == ctx.event_topic and n < 5 and ctx.rel(r) >= ctx.at:
            packet = event_wire.decode(r.data)
            packet.events = []
            out.append(r.copy(data=event_wire.encode(packet)))
            n += 1
    return out, {"packets": n}


def events_outside(records, ctx):
    def edit(packet):
        for i in range(0, 100, 10):
            packet.events[i][0] = packet.width + 10
        for i in range(105, 150, 10):
            packet.events[i][1] = packet.height + 5
        return 15
    out, n, total = _edit_packets(records, ctx, 0.0, 5, edit)
    return out, {"packets": n, "events": total}


def events_backwards(records, ctx):
    def edit(packet):
        for i in (50, 100):
            packet.events[i][2] -= 0.2
        return 2
    out, n, total = _edit_packets(records, ctx, 0.2, 5, edit)
    return out, {"packets": n, "events": total}


def events_far(records, ctx):
    """Copies of three packets with stamps far from every frame: +100 s, +100 s, -30 s."""
    shifts = [100.0, 100.0, -30.0]
    out, n = [], 0
    for r in records:
        out.append(r)
        if r.topic == ctx.event_topic and n < len(shifts) and ctx.rel(r) >= ctx.at + 0.4:
            packet = event_wire.decode(r.data)
            packet.stamp += shifts[n]
            for e in packet.events:
                e[2] += shifts[n]
            out.append(r.copy(data=event_wire.encode(packet)))
            n += 1
    return out, {"packets": n}


def events_none(records, ctx):
    out = [r for r in records if r.topic != ctx.event_topic]
    return out, {"removed": len(records) - len(out)}


# ------------------------------------------------------------------- time


def loop(records, ctx):
    """The same data appended once more (a looped bag): stamps jump back."""
    import bag_records
    first, last = min(r.t for r in records), max(r.t for r in records)
    shift = (last - first) + bag_records.duration(1.0)
    return list(records) + [r.copy(t=r.t + shift) for r in records], {"loops": 1, "restart_at_bag_s": shift.to_sec()}


FAULTS = {
    "imu_gap_short": _imu_gap(0.5),
    "imu_gap_long": _imu_gap(5.0),
    "imu_nan": _imu_value(IMU_NAN_OFFSET, "linear_acceleration", "x", float("nan")),
    "imu_inf": _imu_value(IMU_INF_OFFSET, "angular_velocity", "z", float("inf")),
    "imu_duplicate": imu_duplicate,
    "imu_backwards": imu_backwards,
    "imu_saturated": imu_saturated,
    "imu_half_rate": imu_half_rate,
    "imu_gyro_glitch": _imu_offset("angular_velocity", "z", 5.0, 1.0),
    "imu_acc_glitch": _imu_offset("linear_acceleration", "x", 40.0, 1.0),
    # A gyroscope bias drifting to 1.5 rad/s (beyond the estimator's 1 rad/s
    # range) over 5 s: a bias estimate free to follow it leaves the range.
    "imu_gyro_drift": _imu_ramp("angular_velocity", "z", 1.5, 5.0),
    "image_wrong_size": image_wrong_size,
    "image_rgb8": _convert_all(to_rgb8),
    "image_mono8": _convert_all(to_mono8),
    "image_mono16": _convert_all(to_mono16),
    "image_bad_encoding": image_bad_encoding,
    "image_truncated": image_truncated,
    "image_out_of_order": image_out_of_order,
    "image_missing": image_missing,
    "image_black": image_black,
    "events_empty": events_empty,
    "events_outside": events_outside,
    "events_backwards": events_backwards,
    "events_far": events_far,
    "events_none": events_none,
    "loop": loop,
}
