"""Overlaying ground truth on the estimator's world for rviz.

Both worlds are gravity aligned (z up), so they differ by a translation and a
rotation about z only. The estimator's world starts at its first body pose
with zero yaw; the ground truth is moved so that its pose at a reference time
lands on a target position and heading: by default its own first pose onto
the origin with zero yaw, and once the estimator's first odometry is known,
the ground truth at that stamp onto that odometry pose. This is for viewing;
scoring uses the Umeyama alignment of tools/evaluate.
"""

from poses import Pose, interpolate, quat_from_yaw, quat_mul, rotate, yaw_of


class YawTranslation:
    """world_target <- world_gt: rotation about z, then translation."""

    def __init__(self, yaw=0.0, t=(0.0, 0.0, 0.0)):
        self.q = quat_from_yaw(yaw)
        self.t = tuple(t)

    def apply(self, pose):
        rp = rotate(self.q, pose.p)
        p = tuple(a + b for a, b in zip(rp, self.t))
        return Pose(pose.stamp_ns, p, quat_mul(self.q, pose.q))


def alignment_onto(reference, target_p=(0.0, 0.0, 0.0), target_yaw=0.0):
    """The YawTranslation taking the reference pose onto target_p/target_yaw."""
    yaw = target_yaw - yaw_of(reference.q)
    a = YawTranslation(yaw)
    rp = rotate(a.q, reference.p)
    a.t = tuple(tp - r for tp, r in zip(target_p, rp))
    return a


def align_to_first(poses):
    """Ground truth moved so its first pose is at the origin with zero yaw."""
    if not poses:
        return []
    a = alignment_onto(poses[0])
    return [a.apply(p) for p in poses]


def align_to_estimate(poses, estimate):
    """Ground truth moved so its (interpolated) pose at the estimate's stamp
    coincides with the estimate in position and yaw."""
    if not poses:
        return []
    reference = interpolate(poses, estimate.stamp_ns)
    a = alignment_onto(reference, estimate.p, yaw_of(estimate.q))
    return [a.apply(p) for p in poses]
