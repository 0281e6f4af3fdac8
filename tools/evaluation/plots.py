"""PNG figures (matplotlib, Agg backend: no display needed)."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
import numpy as np  # noqa: E402

from .runs import KNOWN_LEVELS  # noqa: E402
from .table import row_order  # noqa: E402


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_trajectory(path, title, gt_xyz, est_xyz):
    """Top view (x-y) of the aligned estimate over the ground truth."""
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(gt_xyz[:, 0], gt_xyz[:, 1], "k--", lw=1.2, label="ground truth")
    ax.plot(est_xyz[:, 0], est_xyz[:, 1], "-", color="tab:blue", lw=1.2,
            label="estimate (aligned)")
    ax.plot(gt_xyz[0, 0], gt_xyz[0, 1], "ko", ms=4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title, fontsize=9)
    _save(fig, path)


def plot_ate_time(path, title, t, err):
    """Translation error of every matched pose over time."""
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(t, err, "-", color="tab:red", lw=1.0)
    rmse = float(np.sqrt(np.mean(np.square(err)))) if len(err) else float("nan")
    ax.axhline(rmse, color="gray", ls=":", lw=1.0, label=f"RMSE {rmse:.3f} m")
    ax.set_xlabel("time since ground-truth start [s]")
    ax.set_ylabel("ATE [m]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title, fontsize=9)
    _save(fig, path)


def plot_ate_bars(path, entries, alignment_text=""):
    """Grouped bars: one panel per sequence, groups = levels, bars = modes.

    entries: dicts with row, sequence, level, status ('ok'|'fail'|'n/a'),
    ate_rmse. Failed runs are drawn as hatched bars labelled 'fail'.
    """
    sequences = sorted({e["sequence"] for e in entries})
    if not sequences:
        return False
    rows = row_order(e["row"] for e in entries)
    fig, axes = plt.subplots(len(sequences), 1, squeeze=False,
                             figsize=(max(5, 1.6 * len(rows) + 3), 3.2 * len(sequences)))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, seq in zip(axes[:, 0], sequences):
        mine = [e for e in entries if e["sequence"] == seq]
        levels = sorted({e["level"] for e in mine},
                        key=lambda lv: (KNOWN_LEVELS.index(lv) if lv in KNOWN_LEVELS
                                        else len(KNOWN_LEVELS), lv))
        ok_vals = [e["ate_rmse"] for e in mine if e["status"] == "ok"]
        top = max(ok_vals) if ok_vals else 1.0
        width = 0.8 / max(1, len(rows))
        for k, row in enumerate(rows):
            for i, lv in enumerate(levels):
                cell = [e for e in mine if e["row"] == row and e["level"] == lv]
                if not cell:
                    continue
                e = cell[0]
                x = i - 0.4 + width * (k + 0.5)
                color = colors[k % len(colors)]
                if e["status"] == "ok":
                    ax.bar(x, e["ate_rmse"], width, color=color)
                elif e["status"] == "fail":
                    ax.bar(x, 1.1 * top, width, color="none", edgecolor=color,
                           hatch="//")
                    ax.text(x, 0.55 * top, "fail", ha="center", va="center",
                            fontsize=8, rotation=90, color=color)
        handles = [Patch(color=colors[k % len(colors)], label=row)
                   for k, row in enumerate(rows)]
        handles.append(Patch(facecolor="none", edgecolor="gray", hatch="//", label="fail"))
        ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels([lv if lv not in ("", "-") else "(no level)" for lv in levels])
        ax.set_ylabel("ATE RMSE [m]")
        ax.set_ylim(0, 1.35 * top)
        ax.grid(True, axis="y", alpha=0.3)
        ax.set_title(f"{seq}" + (f" ({alignment_text})" if alignment_text else ""), fontsize=9)
    _save(fig, path)
    return True


def plot_roc(path, curves):
    """curves: list of (label, fpr, tpr, auc)."""
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], ":", color="gray", lw=1.0, label="chance")
    for label, fpr, tpr, auc in curves:
        auc_txt = "n/a" if auc is None or not math.isfinite(auc) else f"{auc:.3f}"
        ax.plot(fpr, tpr, lw=1.2, label=f"{label} (AUC {auc_txt})")
    ax.set_xlabel("false positive rate (static pixels)")
    ax.set_ylabel("true positive rate (moving pixels)")
    ax.set_xlim(-0.01, 1.01)   # a perfect curve runs along the axes
    ax.set_ylim(-0.01, 1.01)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title("ROC of dynamicity D against motion masks", fontsize=9)
    _save(fig, path)
