"""Trajectory accuracy with evo: association, alignment, ATE, RPE, pose-time
coverage and the trajectory's part of the failure rule (too few poses, ATE
RMSE above a fraction of the path, or poses for too little of the sequence).

Alignments:
  se3    -- Umeyama rotation + translation, no scale (stereo / VI, metric)
  sim3   -- Umeyama with scale (monocular without metric scale)
  posyaw -- translation + rotation about gravity (z) only, the four
            directions a VI system cannot observe
"""

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .tum_io import to_evo

ALIGNMENTS = {
    "se3": "SE(3) Umeyama, no scale",
    "sim3": "Sim(3) Umeyama, with scale",
    "posyaw": "position + yaw (4-DoF)",
}


@dataclass
class TrajectoryResult:
    ok: bool = False
    reason: str = ""
    n_est: int = 0
    n_gt: int = 0
    n_matched: int = 0
    coverage: float = 0.0          # matched time span / ground-truth span
    # fraction of [gt start + skip_start, gt end] within reach of a pose (see
    # pose_coverage); NaN when that range is empty
    pose_coverage: float = float("nan")
    pose_coverage_skip_s: float = 0.0
    pose_gap_tolerance_s: float = float("nan")
    path_length: float = 0.0       # ground truth over the matched poses [m]
    ate: dict = field(default_factory=dict)   # rmse, mean, median, std, min, max [m]
    ate_percent: float = float("nan")
    rpe_trans_rmse: float = float("nan")      # [m] per rpe_delta metres
    rpe_rot_rmse_deg: float = float("nan")    # [deg] per rpe_delta metres
    rpe_delta_m: float = float("nan")
    # How much longer the estimate is than the ground truth [%], from a
    # Sim(3) fit whatever the alignment: with monocular VIO the spread of the
    # SE(3) ATE between runs is mostly this.
    scale_error_percent: float = float("nan")
    alignment: dict = field(default_factory=dict)
    # arrays for the plots (not written to JSON)
    t: np.ndarray = None
    ate_t: np.ndarray = None
    est_xyz: np.ndarray = None
    gt_xyz: np.ndarray = None

    @property
    def ate_rmse(self):
        return self.ate.get("rmse", float("nan"))

    def to_json(self):
        return {
            "ok": self.ok, "reason": self.reason,
            "n_est": self.n_est, "n_gt": self.n_gt, "n_matched": self.n_matched,
            "coverage": _num(self.coverage), "pose_coverage": _num(self.pose_coverage),
            "pose_coverage_skip_s": _num(self.pose_coverage_skip_s),
            "pose_gap_tolerance_s": _num(self.pose_gap_tolerance_s),
            "path_length": _num(self.path_length),
            "ate": {k: _num(v) for k, v in self.ate.items()},
            "ate_percent": _num(self.ate_percent),
            "rpe_delta_m": _num(self.rpe_delta_m),
            "rpe_trans_rmse": _num(self.rpe_trans_rmse),
            "rpe_rot_rmse_deg": _num(self.rpe_rot_rmse_deg),
            "scale_error_percent": _num(self.scale_error_percent),
            "alignment": self.alignment,
        }


def _num(v):
    """JSON-friendly float (NaN / inf become null)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def posyaw_alignment(src, dst):
    """Rotation about z and translation that best map src (n,3) onto dst."""
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - mu_s, dst - mu_d
    num = np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    den = np.sum(a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])
    yaw = math.atan2(num, den)
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return rot, mu_d - rot @ mu_s


def align(est, ref, method):
    """Align evo trajectory `est` onto `ref` in place; return the parameters."""
    from evo.core import lie_algebra as lie

    if method in ("se3", "sim3"):
        rot, trans, scale = est.align(ref, correct_scale=(method == "sim3"))
    elif method == "posyaw":
        rot, trans = posyaw_alignment(est.positions_xyz, ref.positions_xyz)
        scale = 1.0
        est.transform(lie.se3(rot, trans))
    else:
        raise ValueError(f"unknown alignment {method!r}")
    return {"method": method, "rotation": np.asarray(rot).tolist(),
            "translation": np.asarray(trans).tolist(), "scale": float(scale)}


def scale_error_percent(est, ref):
    """100 (1/s - 1) for the Sim(3) scale s mapping est onto ref: positive
    when the estimate is too long. NaN when the fit is degenerate."""
    try:
        scale = copy.deepcopy(est).align(ref, correct_scale=True)[2]
    except Exception:  # all poses equal: no scale to fit
        return float("nan")
    return 100.0 * (1.0 / scale - 1.0) if scale > 0 else float("nan")


SYNC_METHODS = ("nearest", "interpolate")

# Pose-time coverage: the time between two consecutive poses counts as
# covered only if they are at most this far apart: max(GAP_MIN_S,
# GAP_SPACINGS x the median spacing of the estimate).
GAP_MIN_S = 0.5
GAP_SPACINGS = 3.0


def gap_tolerance(stamps):
    """Largest gap between consecutive poses that still counts as covered [s]."""
    diffs = np.diff(np.sort(np.asarray(stamps, dtype=float)))
    diffs = diffs[diffs > 0]
    spacing = float(np.median(diffs)) if diffs.size else 0.0
    return max(GAP_MIN_S, GAP_SPACINGS * spacing)


def pose_coverage(stamps, gt_start, gt_end, skip_start=3.0, tolerance=None):
    """Fraction of the time range [gt_start + skip_start, gt_end] that is within
    reach of an estimated pose: the time between consecutive pose stamps
    counts where they are at most `tolerance` apart (default gap_tolerance
    of the stamps); before the first pose and after the last nothing counts,
    so a late start, an early end and a gap in the middle (e.g. after a
    reset) all lower it. NaN if the range is empty (sequence shorter than
    skip_start)."""
    lo, hi = float(gt_start) + float(skip_start), float(gt_end)
    if not hi > lo:
        return float("nan")
    t = np.sort(np.asarray(stamps, dtype=float))
    if t.size < 2:
        return 0.0
    tol = gap_tolerance(t) if tolerance is None else float(tolerance)
    a, b = t[:-1], t[1:]
    near = (b - a) <= tol
    covered = np.clip(b[near], lo, hi) - np.clip(a[near], lo, hi)
    return float(min(1.0, np.sum(covered) / (hi - lo)))


def percent_below(value, limit):
    """100 x value as text, rounded so that it does not read as reaching
    100 x limit when it is below it (0.9496 against 0.95: '94.9')."""
    text = f"{100 * value:.0f}"
    if value < limit and float(text) >= 100 * limit:
        text = f"{math.floor(1000 * value) / 10:.1f}"
    return text


def coverage_reason(coverage, min_coverage, skip_start):
    """The failure reason of a run with poses for too little of the sequence."""
    after = f" after its first {skip_start:g} s" if skip_start > 0 else ""
    return (f"poses for {percent_below(coverage, min_coverage)} % of the sequence{after} "
            f"(< {100 * min_coverage:g} %)")


def evaluate_trajectory(est_tum, gt_tum, alignment="se3", max_dt=0.01,
                        min_poses=10, fail_ratio=0.10, rpe_delta=1.0,
                        sync_method="nearest", skip_start=3.0, min_coverage=None):
    """Compare one estimated trajectory with the ground truth.

    Never raises for a bad trajectory: the result then has ok=False and a
    reason. The run fails if it has fewer than min_poses poses (in the file
    or matched to the ground truth within max_dt seconds), or if its ATE RMSE
    exceeds fail_ratio times the ground-truth path length over the matched
    poses, or (with min_coverage set) if its pose_coverage after the first
    skip_start seconds of the ground truth is below min_coverage.
    sync_method "nearest" pairs poses with the nearest stamp, "interpolate"
    resamples the denser trajectory at the stamps of the sparser one (for
    1 Hz ground truth such as ECMD's gt.txt).
    """
    res = TrajectoryResult(n_est=len(est_tum), n_gt=len(gt_tum))
    if len(gt_tum) < 2:
        raise InputError(f"{gt_tum.path}: ground truth has fewer than 2 poses")
    res.pose_coverage_skip_s = float(skip_start)
    if res.n_est:
        res.pose_gap_tolerance_s = gap_tolerance(est_tum.stamps)
    res.pose_coverage = pose_coverage(est_tum.stamps, gt_tum.stamps[0], gt_tum.stamps[-1],
                                      skip_start, res.pose_gap_tolerance_s)
    _compare(res, est_tum, gt_tum, alignment, max_dt, min_poses, fail_ratio, rpe_delta,
             sync_method)
    # Only a run that got an ATE: otherwise its reason already says it all.
    if (min_coverage is not None and res.n_matched >= min_poses
            and math.isfinite(res.pose_coverage) and res.pose_coverage < min_coverage):
        res.ok = False
        why = coverage_reason(res.pose_coverage, min_coverage, skip_start)
        res.reason = f"{res.reason}; {why}" if res.reason else why
    return res


def _compare(res, est_tum, gt_tum, alignment, max_dt, min_poses, fail_ratio, rpe_delta,
             sync_method):
    """ATE / RPE part of evaluate_trajectory, filling in res."""
    from evo.core import metrics, sync
    from evo.core.units import Unit

    if res.n_est == 0:
        res.reason = "trajectory is empty"
        return res
    if res.n_est < min_poses:
        res.reason = f"trajectory too short ({res.n_est} poses < {min_poses})"
        return res

    gt = to_evo(gt_tum, "ground truth")
    est = to_evo(est_tum, "estimate")
    kwargs = {}
    if sync_method == "interpolate":
        from evo.core.sync_method import SyncMethod
        kwargs["sync_method"] = SyncMethod.interpolation
        # evo resamples the denser trajectory at the sparser one's stamps and
        # clamps outside its time range: keep only stamps inside that range
        short, long_ = (gt, est) if gt.num_poses <= est.num_poses else (est, gt)
        inside = np.nonzero((short.timestamps >= long_.timestamps[0])
                            & (short.timestamps <= long_.timestamps[-1]))[0]
        if 0 < inside.size < short.num_poses:
            short.reduce_to_ids(inside)
    elif sync_method != "nearest":
        raise ValueError(f"unknown sync method {sync_method!r}")
    try:
        ref_s, est_s = sync.associate_trajectories(gt, est, max_diff=max_dt, **kwargs)
    except sync.SyncException:
        res.reason = (f"no pose within {max_dt} s of a ground-truth stamp "
                      f"(estimate {est_tum.stamps[0]:.3f}..{est_tum.stamps[-1]:.3f} s, "
                      f"ground truth {gt_tum.stamps[0]:.3f}..{gt_tum.stamps[-1]:.3f} s)")
        return res
    res.n_matched = ref_s.num_poses
    if res.n_matched < min_poses:
        res.reason = (f"only {res.n_matched} poses matched to ground truth "
                      f"within {max_dt} s (< {min_poses})")
        return res

    gt_span = gt_tum.stamps[-1] - gt_tum.stamps[0]
    span = ref_s.timestamps[-1] - ref_s.timestamps[0]
    res.coverage = float(span / gt_span) if gt_span > 0 else 0.0
    res.path_length = float(ref_s.path_length)

    est_a = copy.deepcopy(est_s)
    try:
        res.alignment = align(est_a, ref_s, alignment)
    except Exception as e:  # degenerate geometry (e.g. all poses equal)
        res.reason = f"alignment failed: {e}"
        return res

    res.scale_error_percent = scale_error_percent(est_s, ref_s)

    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref_s, est_a))
    res.ate = {k: float(v) for k, v in ape.get_all_statistics().items()
               if k in ("rmse", "mean", "median", "std", "min", "max")}
    res.t = ref_s.timestamps - gt_tum.stamps[0]
    res.ate_t = np.asarray(ape.error, dtype=float)
    res.est_xyz = est_a.positions_xyz
    res.gt_xyz = ref_s.positions_xyz

    if res.path_length > 0:
        res.ate_percent = 100.0 * res.ate_rmse / res.path_length

    res.rpe_delta_m = float(rpe_delta)
    for relation, attr in ((metrics.PoseRelation.translation_part, "rpe_trans_rmse"),
                           (metrics.PoseRelation.rotation_angle_deg, "rpe_rot_rmse_deg")):
        try:
            rpe = metrics.RPE(relation, delta=rpe_delta, delta_unit=Unit.meters,
                              all_pairs=False)
            rpe.process_data((ref_s, est_a))
            setattr(res, attr, float(rpe.get_statistic(metrics.StatisticsType.rmse)))
        except Exception:  # too short for the delta: leave NaN
            pass

    if res.path_length <= 0:
        res.ok = True
        res.reason = "ground truth does not move: path-length rule not applied"
    elif res.ate_rmse > fail_ratio * res.path_length:
        res.reason = (f"ATE {res.ate_rmse:.3f} m > {100 * fail_ratio:.0f} % of "
                      f"path length {res.path_length:.3f} m")
    else:
        res.ok = True
    return res
