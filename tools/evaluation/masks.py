"""Dynamicity quality against ground-truth motion masks.

Masks: 8-bit PNGs `<t in ns>.png`, 255 (anything > 127) = moving.
Dynamicity maps: 16-bit PNGs `<t in ns>.png`, value D * 65535 (8-bit maps
are accepted and scaled). Frames are matched by the nearest timestamp
within a tolerance (1 ms by default).

ROC AUC is the Mann-Whitney statistic: the probability that a random
moving pixel scores higher than a random static one, ties counting half.
"""

import csv
import os
import re

import numpy as np

from .errors import InputError

_STAMP_RE = re.compile(r"^(\d+)\.png$")
LEVELS = 65536


def list_stamped_pngs(folder):
    """Sorted (stamps_ns int64 array, paths list) of `<ns>.png` in folder."""
    if not os.path.isdir(folder):
        raise InputError(f"{folder}: folder not found")
    items = []
    for name in os.listdir(folder):
        m = _STAMP_RE.match(name)
        if m:
            items.append((int(m.group(1)), os.path.join(folder, name)))
    items.sort()
    return (np.array([s for s, _ in items], dtype=np.int64),
            [p for _, p in items])


def nearest(stamps, t_ns, tol_ns):
    """Index of the stamp nearest to t_ns if within tol_ns, else -1."""
    if stamps.size == 0:
        return -1
    i = int(np.searchsorted(stamps, t_ns))
    best, best_d = -1, None
    for j in (i - 1, i):
        if 0 <= j < stamps.size:
            d = abs(int(stamps[j]) - int(t_ns))
            if best_d is None or d < best_d:
                best, best_d = j, d
    return best if best_d is not None and best_d <= tol_ns else -1


def _open_png(path):
    from PIL import Image

    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            arr = np.array(img)
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: cannot read image: {e}") from None
    if arr.ndim == 3:   # colour or alpha: take the first channel
        arr = arr[..., 0]
    return mode, arr


def load_mask(path):
    """Boolean image, True where moving."""
    _mode, arr = _open_png(path)
    return arr > 127


def load_dynamicity_levels(path):
    """Dynamicity as integer levels 0..65535 (16-bit PNG as is, 8-bit * 257)."""
    mode, arr = _open_png(path)
    if arr.dtype == np.uint8 or mode in ("L", "P", "RGB", "RGBA", "LA"):
        return arr.astype(np.int64) * 257
    return np.clip(arr.astype(np.int64), 0, LEVELS - 1)


def roc_auc(scores, labels):
    """ROC AUC from the ranks of the scores (Mann-Whitney U / (P N)).

    Tied scores get their average rank. NaN if one class is empty.
    """
    scores = np.asarray(scores, dtype=np.float64).ravel()
    labels = np.asarray(labels, dtype=bool).ravel()
    if scores.shape != labels.shape:
        raise ValueError("scores and labels differ in size")
    n_pos = int(labels.sum())
    n_neg = labels.size - n_pos
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    order = np.argsort(scores, kind="mergesort")
    sorted_scores = scores[order]
    # average rank (1-based) of each group of equal scores
    starts = np.concatenate(([0], np.nonzero(np.diff(sorted_scores))[0] + 1))
    ends = np.concatenate((starts[1:], [scores.size]))
    group_rank = (starts + ends + 1) / 2.0
    ranks = np.empty(scores.size)
    ranks[order] = np.repeat(group_rank, ends - starts)
    u = ranks[labels].sum() - n_pos * (n_pos + 1) / 2.0
    return float(u / (n_pos * n_neg))


class LevelHistogram:
    """Streams integer scores 0..levels-1 with labels; exact AUC with ties."""

    def __init__(self, levels=LEVELS):
        self.pos = np.zeros(levels, dtype=np.int64)
        self.neg = np.zeros(levels, dtype=np.int64)

    def add(self, levels, labels):
        levels = np.asarray(levels, dtype=np.int64).ravel()
        labels = np.asarray(labels, dtype=bool).ravel()
        n = self.pos.size
        self.pos += np.bincount(levels[labels], minlength=n)[:n]
        self.neg += np.bincount(levels[~labels], minlength=n)[:n]

    @property
    def n_pos(self):
        return int(self.pos.sum())

    @property
    def n_neg(self):
        return int(self.neg.sum())

    def auc(self):
        p, n = self.n_pos, self.n_neg
        if p == 0 or n == 0:
            return float("nan")
        neg_below = np.cumsum(self.neg) - self.neg
        u = np.sum(self.pos.astype(np.float64) * (neg_below + 0.5 * self.neg))
        return float(u / (float(p) * float(n)))

    def roc_curve(self, max_points=512):
        """(fpr, tpr) for thresholds from high to low, starting at (0, 0)."""
        p, n = self.n_pos, self.n_neg
        if p == 0 or n == 0:
            return np.array([0.0, 1.0]), np.array([0.0, 1.0])
        used = np.nonzero(self.pos + self.neg)[0][::-1]
        tpr = np.concatenate(([0.0], np.cumsum(self.pos[used]) / p))
        fpr = np.concatenate(([0.0], np.cumsum(self.neg[used]) / n))
        if fpr.size > max_points:
            keep = np.unique(np.linspace(0, fpr.size - 1, max_points).astype(int))
            fpr, tpr = fpr[keep], tpr[keep]
        return fpr, tpr


def dynamicity_auc(dyn_dir, masks_dir, tol_ns=1_000_000):
    """ROC AUC of all dynamicity pixels against the masks (pooled over frames).

    Returns a dict with auc, frame counts, pixel counts and the ROC curve
    (fpr, tpr as lists). Raises InputError if no frame could be scored.
    """
    d_stamps, d_paths = list_stamped_pngs(dyn_dir)
    m_stamps, m_paths = list_stamped_pngs(masks_dir)
    if not d_paths:
        raise InputError(f"{dyn_dir}: no <t ns>.png dynamicity maps")
    if not m_paths:
        raise InputError(f"{masks_dir}: no <t ns>.png masks")
    hist = LevelHistogram()
    used, unmatched, bad_size = 0, 0, 0
    for t, path in zip(d_stamps, d_paths):
        j = nearest(m_stamps, t, tol_ns)
        if j < 0:
            unmatched += 1
            continue
        levels = load_dynamicity_levels(path)
        mask = load_mask(m_paths[j])
        if levels.shape != mask.shape:
            bad_size += 1
            continue
        hist.add(levels, mask)
        used += 1
    if used == 0:
        why = (f"sizes differ from the masks in {bad_size} frames"
               if bad_size else f"none within {tol_ns / 1e6:g} ms of a mask")
        raise InputError(f"{dyn_dir}: no dynamicity map matched a mask ({why})")
    fpr, tpr = hist.roc_curve()
    return {"auc": hist.auc(), "n_frames": used, "n_unmatched": unmatched,
            "n_size_mismatch": bad_size, "n_moving_px": hist.n_pos,
            "n_static_px": hist.n_neg, "fpr": fpr.tolist(), "tpr": tpr.tolist()}


WEIGHT_COLUMNS = ("t", "feature_id", "u", "v", "dynamicity", "weight")


def read_weights(path):
    """weights.csv -> dict of numpy arrays t, u, v, dynamicity, weight.

    The header line is optional (columns then in the order
    t,feature_id,u,v,dynamicity,weight); with a header the columns are found
    by name. Bad lines raise InputError with file:line.
    """
    if not os.path.isfile(path):
        raise InputError(f"{path}: weights file not found")
    cols = {name: i for i, name in enumerate(WEIGHT_COLUMNS)}
    rows = []
    with open(path, "r", encoding="utf-8", newline="") as f:
        for lineno, rec in enumerate(csv.reader(f), start=1):
            if not rec or (len(rec) == 1 and not rec[0].strip()):
                continue
            if rec[0].strip().startswith("#"):
                continue
            fields = [x.strip() for x in rec]
            if lineno == 1 and not _is_number(fields[0]):
                names = [x.lower() for x in fields]
                missing = [c for c in ("t", "u", "v", "dynamicity", "weight")
                           if c not in names]
                if missing:
                    raise InputError(f"{path}:1: header lacks column(s) {', '.join(missing)}")
                cols = {name: names.index(name) for name in names}
                continue
            need = max(cols[c] for c in ("t", "u", "v", "dynamicity", "weight"))
            if len(fields) <= need:
                raise InputError(f"{path}:{lineno}: expected {need + 1} fields, got {len(fields)}")
            try:
                rows.append([float(fields[cols[c]])
                             for c in ("t", "u", "v", "dynamicity", "weight")])
            except ValueError:
                raise InputError(f"{path}:{lineno}: not a number in {','.join(fields)[:60]!r}") from None
    data = np.asarray(rows, dtype=np.float64).reshape(-1, 5)
    return {k: data[:, i] for i, k in enumerate(("t", "u", "v", "dynamicity", "weight"))}


def _is_number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def _median(x):
    return float(np.median(x)) if np.size(x) else float("nan")


def weight_separation(weights_path, masks_dir, tol_ns=1_000_000):
    """Medians of weight and dynamicity for features on moving pixels (in a
    mask) versus static pixels, plus the AUC of (1 - weight) as a detector of
    moving features. Raises InputError if no feature could be placed."""
    w = read_weights(weights_path)
    m_stamps, m_paths = list_stamped_pngs(masks_dir)
    if not m_paths:
        raise InputError(f"{masks_dir}: no <t ns>.png masks")
    n = w["t"].size
    inside = np.zeros(n, dtype=bool)
    placed = np.zeros(n, dtype=bool)
    t_ns = np.round(w["t"] * 1e9).astype(np.int64)
    unmatched_rows = 0
    order = np.argsort(t_ns, kind="stable")
    frames, starts = np.unique(t_ns[order], return_index=True)
    for t, rows in zip(frames, np.split(order, starts[1:])):
        j = nearest(m_stamps, t, tol_ns)
        if j < 0:
            unmatched_rows += rows.size
            continue
        mask = load_mask(m_paths[j])
        h, wd = mask.shape
        u = np.floor(w["u"][rows] + 0.5).astype(np.int64)
        v = np.floor(w["v"][rows] + 0.5).astype(np.int64)
        ok = (u >= 0) & (u < wd) & (v >= 0) & (v < h)
        inside[rows[ok]] = mask[v[ok], u[ok]]
        placed[rows[ok]] = True
    if not placed.any():
        raise InputError(f"{weights_path}: no feature matched a mask "
                         f"within {tol_ns / 1e6:g} ms")
    moving = placed & inside
    static = placed & ~inside
    return {
        "n_features": int(n), "n_moving": int(moving.sum()), "n_static": int(static.sum()),
        "n_unmatched": int(unmatched_rows),
        "n_outside_image": int(n - unmatched_rows - placed.sum()),
        "median_weight_moving": _median(w["weight"][moving]),
        "median_weight_static": _median(w["weight"][static]),
        "median_dynamicity_moving": _median(w["dynamicity"][moving]),
        "median_dynamicity_static": _median(w["dynamicity"][static]),
        "weight_auc": roc_auc(1.0 - w["weight"][placed], inside[placed]),
        "dynamicity_auc": roc_auc(w["dynamicity"][placed], inside[placed]),
    }
