"""Synthetic trajectories, runs and masks for the evaluation-tool tests."""

import json
import os
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(REPO, "tools")
if TOOLS not in sys.path:
    sys.path.insert(0, TOOLS)

from evaluation.tum_io import write_tum  # noqa: E402


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rot_from_axis_angle(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def quat_xyzw_from_matrix(r):
    """Unit quaternion (x, y, z, w) of a rotation matrix."""
    m = r
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


def ground_truth(n=400, dt=0.05, t0=100.0):
    """A curvy 3-D drive: returns stamps, xyz (n,3), rotations (n,3,3)."""
    t = t0 + dt * np.arange(n)
    s = t - t0
    xyz = np.stack([5.0 * s + 3.0 * np.sin(0.3 * s),
                    8.0 * np.sin(0.15 * s),
                    0.5 * np.sin(0.5 * s)], axis=1)
    vel = np.gradient(xyz, axis=0)
    yaw = np.arctan2(vel[:, 1], vel[:, 0])
    rots = np.stack([rot_z(a) @ rot_from_axis_angle([1, 0, 0], 0.05 * np.sin(0.7 * si))
                     for a, si in zip(yaw, s)])
    return t, xyz, rots


def random_se3(rng, yaw_only=False):
    if yaw_only:
        r = rot_z(rng.uniform(-np.pi, np.pi))
    else:
        r = rot_from_axis_angle(rng.normal(size=3), rng.uniform(0.2, 3.0))
    return r, rng.uniform(-50, 50, size=3)


def transformed(xyz, rots, r, t, scale=1.0):
    """World change x -> r (scale x) + t applied to a whole trajectory."""
    return (scale * xyz) @ r.T + t, np.einsum("ij,njk->nik", r, rots)


def quats(rots):
    return np.stack([quat_xyzw_from_matrix(r) for r in rots])


def write_run(folder, stamps, xyz, rots, summary=None):
    os.makedirs(folder, exist_ok=True)
    write_tum(os.path.join(folder, "trajectory_tum.txt"), stamps, xyz, quats(rots))
    if summary is not None:
        with open(os.path.join(folder, "summary.json"), "w") as f:
            json.dump(summary, f)


def write_gt(path, stamps, xyz, rots):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_tum(path, stamps, xyz, quats(rots))


def write_png16(path, levels):
    from PIL import Image

    arr = np.asarray(levels, dtype=np.uint16)
    Image.fromarray(arr).save(path)


def write_png8(path, values):
    from PIL import Image

    Image.fromarray(np.asarray(values, dtype=np.uint8)).save(path)


def make_run(tmp, name, rng, noise=0.0, drift=0.0, n=400, summary=None, gt=None):
    """A run folder whose trajectory is the ground truth in another world
    frame (random SE(3)) plus white noise `noise` [m per axis] and a drift
    growing linearly to `drift` [m] at the end."""
    stamps, xyz, rots = gt if gt is not None else ground_truth(n)
    r, t = random_se3(rng)
    est = xyz + rng.normal(scale=noise, size=xyz.shape) if noise else xyz.copy()
    if drift:
        est = est + np.linspace(0, 1, len(est))[:, None] * np.array([drift, -drift, 0.0])
    est, erots = transformed(est, rots, r, t)
    folder = os.path.join(tmp, name)
    write_run(folder, stamps, est, erots, summary)
    return folder
