"""ATE after SE(3) alignment, for the end-to-end rostest (numpy only, no ROS).

Positions are N x 3 arrays; stamps are seconds (float) or nanoseconds (int).
"""

import numpy as np


class TrajectoryError(ValueError):
    """Unusable trajectory input; the message names what is wrong."""


def read_tum(path):
    """(stamps [s], positions N x 3) of a TUM file `t tx ty tz qx qy qz qw`."""
    stamps, positions = [], []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            fields = line.replace(",", " ").split()
            if not fields or fields[0].startswith("#"):
                continue
            if len(fields) < 8:
                raise TrajectoryError("%s:%d: expected 8 columns (t x y z qx qy qz qw), got %d"
                                      % (path, number, len(fields)))
            try:
                values = [float(v) for v in fields[:8]]
            except ValueError:
                raise TrajectoryError("%s:%d: not a number in %r" % (path, number, line.strip()))
            stamps.append(values[0])
            positions.append(values[1:4])
    if len(stamps) < 2:
        raise TrajectoryError("%s: fewer than 2 poses" % path)
    stamps = np.asarray(stamps)
    if np.any(np.diff(stamps) <= 0):
        raise TrajectoryError("%s: stamps are not strictly increasing" % path)
    return stamps, np.asarray(positions)


def interpolate_positions(ref_stamps, ref_positions, stamps):
    """Reference positions at `stamps` (linear); mask of stamps inside the reference span."""
    stamps = np.asarray(stamps, dtype=float)
    inside = (stamps >= ref_stamps[0]) & (stamps <= ref_stamps[-1])
    out = np.column_stack([np.interp(stamps, ref_stamps, ref_positions[:, k]) for k in range(3)])
    return out, inside


def umeyama_se3(source, target):
    """R, t minimizing sum |R source_i + t - target_i|^2 (rotation, no scale)."""
    source, target = np.asarray(source, float), np.asarray(target, float)
    if source.shape != target.shape or source.ndim != 2 or source.shape[1] != 3 or len(source) < 3:
        raise TrajectoryError("alignment needs two matching N x 3 arrays with N >= 3, got %s and %s"
                              % (source.shape, target.shape))
    mu_s, mu_t = source.mean(axis=0), target.mean(axis=0)
    covariance = (target - mu_t).T @ (source - mu_s) / len(source)
    u, _, vt = np.linalg.svd(covariance)
    # Reflection guard: the best proper rotation, not a mirror.
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u) * np.linalg.det(vt)) or 1.0])
    rotation = u @ d @ vt
    return rotation, mu_t - rotation @ mu_s


def ate_rmse(estimate, reference):
    """RMSE of the position error after SE(3) alignment of estimate onto reference."""
    rotation, translation = umeyama_se3(estimate, reference)
    aligned = estimate @ rotation.T + translation
    return float(np.sqrt(np.mean(np.sum((aligned - reference) ** 2, axis=1))))


def path_length(positions):
    return float(np.sum(np.linalg.norm(np.diff(np.asarray(positions, float), axis=0), axis=1)))
