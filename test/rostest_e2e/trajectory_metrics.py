"""ATE after SE(3) alignment, for the end-to-end rostest (no ROS; the
project venv's numpy and evo, and tools/evaluate's TUM reader).

Positions are N x 3 arrays; stamps are seconds (float) or nanoseconds (int).
"""

import os
import sys

import numpy as np
from evo.core.geometry import umeyama_alignment

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from evaluation import tum_io  # noqa: E402
from evaluation.errors import InputError  # noqa: E402


class TrajectoryError(ValueError):
    """Unusable trajectory input; the message names what is wrong."""


def read_tum(path):
    """(stamps [s], positions N x 3) of a TUM file `t tx ty tz qx qy qz qw`,
    read by tools/evaluate's reader (its rules: sorted, repeated stamps once)."""
    try:
        tum = tum_io.read_tum(path)
    except InputError as e:
        raise TrajectoryError(str(e)) from None
    if len(tum) < 2:
        raise TrajectoryError("%s: fewer than 2 poses" % path)
    return tum.stamps, tum.xyz


def interpolate_positions(ref_stamps, ref_positions, stamps):
    """Reference positions at `stamps` (linear); mask of stamps inside the reference span."""
    stamps = np.asarray(stamps, dtype=float)
    inside = (stamps >= ref_stamps[0]) & (stamps <= ref_stamps[-1])
    out = np.column_stack([np.interp(stamps, ref_stamps, ref_positions[:, k]) for k in range(3)])
    return out, inside


def umeyama_se3(source, target):
    """R, t minimizing sum |R source_i + t - target_i|^2 (rotation, no scale):
    evo's Umeyama alignment, the one tools/evaluate uses."""
    source, target = np.asarray(source, float), np.asarray(target, float)
    if source.shape != target.shape or source.ndim != 2 or source.shape[1] != 3 or len(source) < 3:
        raise TrajectoryError("alignment needs two matching N x 3 arrays with N >= 3, got %s and %s"
                              % (source.shape, target.shape))
    rotation, translation, _ = umeyama_alignment(source.T, target.T, with_scale=False)
    return rotation, translation


def ate_rmse(estimate, reference):
    """RMSE of the position error after SE(3) alignment of estimate onto reference."""
    rotation, translation = umeyama_se3(estimate, reference)
    aligned = estimate @ rotation.T + translation
    return float(np.sqrt(np.mean(np.sum((aligned - reference) ** 2, axis=1))))


def path_length(positions):
    return float(np.sum(np.linalg.norm(np.diff(np.asarray(positions, float), axis=0), axis=1)))
