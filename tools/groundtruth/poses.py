"""A timed pose and the little quaternion algebra the ground-truth tools need.

Times are integer nanoseconds so that bag stamps and text stamps survive a
round trip exactly; quaternions are (x, y, z, w) tuples, Hamilton convention.
Pure Python: Debian's python3 (the one with rospy/rosbag) has no numpy here.
"""

import math
from collections import namedtuple
from decimal import Decimal, InvalidOperation


class GroundTruthError(Exception):
    """Bad input; the message is one line naming the file, line or topic."""


# stamp_ns: int; p: (x, y, z); q: (x, y, z, w), unit norm
Pose = namedtuple("Pose", "stamp_ns p q")


def stamp_from_text(text, where=""):
    """Seconds as decimal text -> int ns, exactly. Integers beyond 1e15 are
    taken as nanoseconds already (no plausible clock has 1e15 s)."""
    try:
        value = Decimal(text)
    except InvalidOperation:
        raise GroundTruthError("%snot a timestamp: %r" % (where, text)) from None
    if not value.is_finite() or value < 0:
        raise GroundTruthError("%sbad timestamp: %r" % (where, text))
    if value >= Decimal(10) ** 15 and value == value.to_integral_value():
        return int(value)
    return int((value * 1000000000).to_integral_value())


def stamp_from_ros(secs, nsecs):
    return int(secs) * 1000000000 + int(nsecs)


def format_stamp(stamp_ns):
    """int ns -> 'sssss.nnnnnnnnn' (the %.9f layout, without float rounding)."""
    return "%d.%09d" % divmod(stamp_ns, 1000000000)


def normalized(q, where=""):
    n = math.sqrt(sum(c * c for c in q))
    if not math.isfinite(n) or n < 1e-9:
        raise GroundTruthError("%szero or invalid quaternion %r" % (where, tuple(q)))
    return tuple(c / n for c in q)


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q, v):
    """q * v * q^-1 for a 3-vector v."""
    x, y, z, _ = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))
    return (x, y, z)


def yaw_of(q):
    """Heading about world z of the body x axis (ZYX Euler yaw)."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quat_from_yaw(yaw):
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def slerp(a, b, s):
    dot = sum(x * y for x, y in zip(a, b))
    if dot < 0.0:  # take the short way round
        b = tuple(-c for c in b)
        dot = -dot
    if dot > 0.9995:
        return normalized(tuple(x + s * (y - x) for x, y in zip(a, b)))
    theta = math.acos(min(1.0, dot))
    sa = math.sin((1.0 - s) * theta) / math.sin(theta)
    sb = math.sin(s * theta) / math.sin(theta)
    return tuple(sa * x + sb * y for x, y in zip(a, b))


def interpolate(poses, stamp_ns):
    """Pose at stamp_ns from time-sorted poses (clamped at both ends)."""
    if not poses:
        raise GroundTruthError("no poses to interpolate")
    if stamp_ns <= poses[0].stamp_ns:
        return poses[0]._replace(stamp_ns=stamp_ns)
    if stamp_ns >= poses[-1].stamp_ns:
        return poses[-1]._replace(stamp_ns=stamp_ns)
    lo, hi = 0, len(poses) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if poses[mid].stamp_ns <= stamp_ns:
            lo = mid
        else:
            hi = mid
    a, b = poses[lo], poses[hi]
    s = (stamp_ns - a.stamp_ns) / float(b.stamp_ns - a.stamp_ns)
    p = tuple(x + s * (y - x) for x, y in zip(a.p, b.p))
    return Pose(stamp_ns, p, slerp(a.q, b.q, s))


def sorted_unique(poses):
    """Sorted by time; of several poses with one stamp the first is kept."""
    out = []
    for pose in sorted(poses, key=lambda p: p.stamp_ns):
        if out and out[-1].stamp_ns == pose.stamp_ns:
            continue
        out.append(pose)
    return out
