"""Reading and writing TUM trajectory files (`t tx ty tz qx qy qz qw`).

Blank lines and lines starting with '#' are skipped; fields may be separated
by spaces, tabs or commas. Any other malformed line raises InputError naming
the file and the line number.
"""

import math
import os
from dataclasses import dataclass

import numpy as np

from .errors import InputError


@dataclass
class Tum:
    """A trajectory as plain arrays: stamps (n,), xyz (n, 3), quat_xyzw (n, 4)."""

    stamps: np.ndarray
    xyz: np.ndarray
    quat_xyzw: np.ndarray
    path: str = ""

    def __len__(self):
        return int(self.stamps.shape[0])


def _parse_line(text, path, lineno):
    fields = text.replace(",", " ").split()
    if len(fields) != 8:
        raise InputError(
            f"{path}:{lineno}: expected 8 fields 't tx ty tz qx qy qz qw', "
            f"got {len(fields)}: {text.strip()[:60]!r}")
    try:
        values = [float(f) for f in fields]
    except ValueError:
        raise InputError(
            f"{path}:{lineno}: not a number in {text.strip()[:60]!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"{path}:{lineno}: NaN or infinite value")
    qnorm = math.sqrt(sum(v * v for v in values[4:8]))
    if qnorm < 1e-6:
        raise InputError(f"{path}:{lineno}: zero quaternion")
    return values


def read_tum(path):
    """Parse a TUM file. Raises InputError on a missing file or a bad line.

    Poses are sorted by time; repeated timestamps keep their first pose.
    """
    if not os.path.isfile(path):
        raise InputError(f"{path}: trajectory file not found")
    rows = []
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as f:
            for lineno, text in enumerate(f, start=1):
                stripped = text.strip()
                if not stripped or stripped.startswith("#"):
                    continue
                rows.append(_parse_line(stripped, path, lineno))
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    if not rows:
        return Tum(np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4)), path)
    data = np.asarray(rows, dtype=np.float64)
    order = np.argsort(data[:, 0], kind="stable")
    data = data[order]
    keep = np.concatenate(([True], np.diff(data[:, 0]) > 0))
    data = data[keep]
    quat = data[:, 4:8] / np.linalg.norm(data[:, 4:8], axis=1, keepdims=True)
    return Tum(data[:, 0].copy(), data[:, 1:4].copy(), quat, path)


def write_tum(path, stamps, xyz, quat_xyzw):
    """Write a TUM file with nanosecond-resolution stamps."""
    with open(path, "w", encoding="utf-8") as f:
        for t, p, q in zip(stamps, xyz, quat_xyzw):
            f.write(f"{t:.9f} {p[0]:.9f} {p[1]:.9f} {p[2]:.9f} "
                    f"{q[0]:.9f} {q[1]:.9f} {q[2]:.9f} {q[3]:.9f}\n")


def to_evo(tum, name=None):
    """Convert to evo's PoseTrajectory3D (evo wants quaternions as w x y z)."""
    from evo.core.trajectory import PoseTrajectory3D

    if len(tum) == 0:
        raise InputError(f"{tum.path or name}: trajectory is empty")
    wxyz = tum.quat_xyzw[:, [3, 0, 1, 2]]
    return PoseTrajectory3D(positions_xyz=tum.xyz.copy(),
                            orientations_quat_wxyz=wxyz.copy(),
                            timestamps=tum.stamps.copy(),
                            name=name or tum.path)
