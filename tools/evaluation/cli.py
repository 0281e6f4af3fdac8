"""`tools/evaluate`: accuracy and dynamicity quality of E2-VINS runs."""

import argparse
import csv
import json
import math
import os
import re
import sys

from . import masks as masks_mod
from .errors import InputError
from .metrics import ALIGNMENTS, SYNC_METHODS, evaluate_trajectory
from .runs import describe_run, expand_run_args
from . import repeats
from .table import SUMMARY_SEQUENCE as GEOMEAN_COLUMN, Table, column_title, fmt
from .tum_io import read_tum

PROG = "evaluate"

DESCRIPTION = """\
Evaluate E2-VINS runs against ground truth (ATE / RPE with evo) and, given
motion masks, the quality of the dynamicity maps and feature weights.

Each RUN is a folder with trajectory_tum.txt ('t tx ty tz qx qy qz qw') and
optionally summary.json ("mode", "sequence", "level", "layout",
"initialized", ...), weights.csv ('t,feature_id,u,v,dynamicity,weight') and
dynamicity/<t ns>.png (16-bit, D * 65535). A folder that is not a run but
holds runs below it (e.g. the --out folder of tools/run_suite) is expanded.

Ground truth: --gt FILE, else groundtruth.txt (or gt.txt) inside the run
folder, else beside it (in its parent folder). Motion masks: --masks DIR
(8-bit <t ns>.png, 255 = moving), else a masks/ folder inside or beside the
run; frames are matched by the nearest stamp within --mask-tol-ms.

Table rows are modes (summary.json "mode", else the folder name), columns
are sequence x level (summary.json, else parsed from folder names such as
<layout>_<level>_s<seed>/<mode> or, from tools/run_suite --generate,
<layout>_<scenario>_<level>_s<seed>/<mode>, whose column is
"<layout>_<scenario>_s<seed> <level>").

Failure rule: a run fails ("fail" in the table), whatever its ATE, when
  - it did not initialize, or the runner exited with an error,
  - its summary.json says "resets" > 0 (unless --allow-resets; the reason
    quotes "reset_reasons"),
  - its trajectory is missing, empty or shorter than --min-poses poses (in
    the file or matched to the ground truth),
  - it has poses for less than --min-coverage (default 95 %) of the
    sequence's time after its first --skip-start seconds (default 3 s):
    "pose_coverage" is the fraction of [ground-truth start + skip, ground-
    truth end] within reach of a pose, where the time between consecutive
    poses counts if they are at most max(0.5 s, 3 x the median pose spacing)
    apart (a gap after a reset, a late start or an early end all lower it),
  - or its ATE RMSE exceeds --fail-ratio of the ground-truth path length.
The reset and coverage rules are the project's targets and on by default
(--allow-resets --min-coverage 0 give the old rule). "n/a" means a run
could not be judged (e.g. no ground truth).

Repeats: runs of one sequence and mode whose summary.json "start_s" differ
(tools/run_suite --repeats) share a cell, which then shows the median, the
range and the number of failures ("0.42 (0.31-0.87, 3 runs)"); a failed
repeat counts as infinitely bad in the median. Other runs that would share a
cell get rows of their own, labelled with their folder.

Written to --out: table.md (also ATE relative to mode off, median over
median, where a column has one off row, with "[lo-hi]", the 90 % bootstrap
interval over the repeats when both modes have three or more, and per level
the geometric mean of the ratios; the geometric mean of the ATE over the
sequences of each level per mode, over the sequences that did not fail, with
a 90 % bootstrap interval over sequences and repeats; failed runs of runs
and the time to initialize per cell), table.csv (ATE RMSE table), runs.csv
(one line per run, all numbers, including pose_coverage, resets,
time_to_initialize_s (-1: never) and scale_error_percent: how much longer the
estimate is than the ground truth from a Sim(3) fit, whatever --align says),
results.json (all numbers and the alignment used)
and plots/*.png (trajectory top view and ATE over time per run, ATE per
level per mode, ROC of the dynamicity maps)."""

EPILOG = """\
example:
  tools/evaluate --out results/eval --align se3 \\
      results/ecmd_high_s1/off results/ecmd_high_s1/residual results/ecmd_high_s1/events
  tools/evaluate --out results/eval --masks data/ecmd_high_s1/masks results/
  tools/evaluate --out ecmd_eval --gt Dense_street_day_easy_a/gt.txt \\
      --sync interpolate --max-dt 0.05 runs/Dense_street_day_easy_a/events

exit status: 0 if at least one run got an ATE, 1 if nothing could be
evaluated, 2 on bad command-line arguments."""


def build_parser():
    p = argparse.ArgumentParser(
        prog=PROG, description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", metavar="RUN", help="run folder(s)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (created if needed)")
    p.add_argument("--gt", metavar="FILE",
                   help="ground-truth TUM file for all runs (default: groundtruth.txt "
                        "in or beside each run)")
    p.add_argument("--masks", metavar="DIR",
                   help="motion-mask folder for all runs (default: masks/ in or beside "
                        "each run, if any)")
    p.add_argument("--align", choices=sorted(ALIGNMENTS), default="se3",
                   help="trajectory alignment: se3 = rotation+translation, no scale "
                        "(default, metric VI); sim3 = with scale; posyaw = translation + "
                        "yaw only")
    p.add_argument("--max-dt", type=float, default=0.01, metavar="SEC",
                   help="max time difference when matching poses to ground truth "
                        "(default 0.01 s)")
    p.add_argument("--sync", choices=SYNC_METHODS, default="nearest",
                   help="pose association: nearest stamp within --max-dt (default), or "
                        "interpolate the denser trajectory at the sparser one's stamps "
                        "(for sparse ground truth, e.g. ECMD's 1 Hz gt.txt with "
                        "--max-dt 0.05)")
    p.add_argument("--min-poses", type=int, default=10, metavar="N",
                   help="fewer (matched) poses than this is a failure (default 10)")
    p.add_argument("--fail-ratio", type=float, default=0.10, metavar="F",
                   help="ATE RMSE above F x path length is a failure (default 0.10)")
    p.add_argument("--min-coverage", type=float, default=0.95, metavar="F",
                   help="poses for less than this fraction of the sequence's time after "
                        "its first --skip-start seconds is a failure (default 0.95; 0 turns "
                        "the rule off)")
    p.add_argument("--skip-start", type=float, default=3.0, metavar="S",
                   help="seconds at the start of the ground truth that pose coverage "
                        "ignores (initialization; default 3.0)")
    p.add_argument("--allow-resets", action="store_true",
                   help='do not count a run whose summary.json has "resets" > 0 as a '
                        "failure (by default it is one)")
    p.add_argument("--rpe-delta", type=float, default=1.0, metavar="M",
                   help="RPE over pose pairs this many metres apart (default 1.0)")
    p.add_argument("--mask-tol-ms", type=float, default=1.0, metavar="MS",
                   help="max stamp difference between a map/feature frame and its mask "
                        "(default 1 ms)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    return p


def error(msg):
    print(f"{PROG}: error: {msg}", file=sys.stderr)


def warn(msg):
    print(f"{PROG}: warning: {msg}", file=sys.stderr)


class GroundTruthCache:
    def __init__(self):
        self._cache = {}

    def get(self, path):
        key = os.path.realpath(path)
        if key not in self._cache:
            try:
                self._cache[key] = read_tum(path)
            except InputError as e:
                self._cache[key] = e
        value = self._cache[key]
        if isinstance(value, InputError):
            raise value
        return value


def evaluate_run(path, args, gt_cache):
    """Evaluate one run folder; returns (record dict, TrajectoryResult|None)."""
    info = describe_run(path, gt=args.gt, masks=args.masks)
    for note in info.notes:
        error(note)
    rec = {
        "path": path, "mode": info.mode, "row": info.mode,
        "sequence": info.column[0], "level": info.column[1],
        "layout": info.layout, "seed": info.seed, "summary": info.summary,
        "scenario": info.scenario,
        "ground_truth": info.gt_path or None, "status": "n/a", "reason": "",
        "pose_coverage": None, "resets": resets_of(info.summary),
        "time_to_initialize_s": number_or_none(info.summary.get("time_to_initialize_s")),
        "trajectory": None, "masks": None,
    }
    reasons = []
    failed = False
    if not os.path.isdir(path):
        error(f"{path}: run folder not found")
        rec.update(status="fail", reason="run folder not found")
        return rec, None
    if info.summary.get("initialized") is False:
        failed = True
        reasons.append("not initialized")
    code = info.summary.get("runner_exit_code")
    if code not in (None, 0):
        failed = True
        why = info.summary.get("runner_error") or ""
        reasons.append(f"runner exited with code {code}" + (f" ({why})" if why else ""))
    if rec["resets"] and not args.allow_resets:
        failed = True
        reasons.append(reset_reason(rec["resets"], info.summary.get("reset_reasons")))

    traj = None
    if not os.path.isfile(info.trajectory_path):
        if not failed:  # else the summary already says why
            reasons.append("no trajectory_tum.txt")
        failed = True
        if info.summary.get("initialized") is not False:
            error(f"{info.trajectory_path}: trajectory file not found")
    else:
        try:
            traj = read_tum(info.trajectory_path)
        except InputError as e:
            failed = True
            reasons.append(str(e))
            error(str(e))

    result = None
    if traj is not None:
        if not info.gt_path:
            msg = (f"{path}: no ground truth found (pass --gt or put groundtruth.txt "
                   "in the run folder or its parent)")
            error(msg)
            reasons.append("no ground truth")
        else:
            try:
                gt = gt_cache.get(info.gt_path)
                result = evaluate_trajectory(
                    traj, gt, alignment=args.align, max_dt=args.max_dt,
                    min_poses=args.min_poses, fail_ratio=args.fail_ratio,
                    rpe_delta=args.rpe_delta, sync_method=args.sync,
                    skip_start=args.skip_start,
                    min_coverage=args.min_coverage if args.min_coverage > 0 else None)
                rec["trajectory"] = result.to_json()
                rec["pose_coverage"] = rec["trajectory"]["pose_coverage"]
                if not result.ok:
                    failed = True
                if result.reason:
                    reasons.append(result.reason)
            except InputError as e:
                error(str(e))
                reasons.append(str(e))

    if failed:
        rec["status"] = "fail"
    elif result is not None:
        rec["status"] = "ok"
    rec["reason"] = "; ".join(reasons)
    rec["masks"] = evaluate_masks(info, args)
    return rec, result


def number_or_none(value):
    """A finite float, else None (absent, null, text)."""
    if isinstance(value, bool):
        return None
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def resets_of(summary):
    """summary.json "resets" as an int, None if absent or not a number."""
    value = number_or_none((summary or {}).get("resets"))
    return None if value is None else int(value)


def reset_reason(count, reasons, shown=3):
    """'1 reset (position jump of 2.46 m in one solve)'; several reasons are
    joined with ' | ', at most `shown` of them."""
    text = f"{count} reset{'' if count == 1 else 's'}"
    if not isinstance(reasons, (list, tuple)):
        reasons = [reasons] if reasons else []
    reasons = [str(r).strip() for r in reasons if str(r).strip()]
    if reasons:
        more = len(reasons) - shown
        text += " (" + " | ".join(reasons[:shown]) + (f" | {more} more" if more > 0 else "") + ")"
    return text


def evaluate_masks(info, args):
    """Dynamicity AUC and weight separation, or None without masks/data."""
    if not info.masks_dir:
        return None
    has_dyn = os.path.isdir(info.dynamicity_dir)
    has_w = os.path.isfile(info.weights_path)
    if not has_dyn and not has_w:
        if args.masks:
            warn(f"{info.path}: no dynamicity/ or weights.csv to score against the masks")
        return None
    tol_ns = int(round(args.mask_tol_ms * 1e6))
    out = {"masks_dir": info.masks_dir}
    if has_dyn:
        try:
            out["dynamicity"] = masks_mod.dynamicity_auc(info.dynamicity_dir,
                                                         info.masks_dir, tol_ns)
        except InputError as e:
            error(str(e))
            out["dynamicity_error"] = str(e)
    if has_w:
        try:
            out["weights"] = masks_mod.weight_separation(info.weights_path,
                                                         info.masks_dir, tol_ns)
        except InputError as e:
            error(str(e))
            out["weights_error"] = str(e)
    return out


def disambiguate_rows(records):
    """Two runs in the same cell: label rows with the run folder as well,
    unless they are repeats (see repeats.py), which share one cell."""
    cells = {}
    for r in records:
        cells.setdefault((r["row"], r["sequence"], r["level"]), []).append(r)
    for group in cells.values():
        if len(group) > 1 and not repeats.are_repeats(group):
            for r in group:
                r["row"] = f'{r["mode"]} [{os.path.normpath(r["path"])}]'


def ate_rmse(rec):
    return ((rec["trajectory"] or {}).get("ate") or {}).get("rmse")


def ate_percent(rec):
    return (rec["trajectory"] or {}).get("ate_percent")


def ratio_to_off_table(records):
    """ATE RMSE of every other mode over that of mode off in the same column
    (the form of the targets), medians over repeats, with the 90 % bootstrap
    interval over repeats where both cells have three or more; only columns
    with one off row (several off runs that are not repeats get their own
    rows). Per level with two or more sequences, a 'geomean <level>' column."""
    level_pct = round(100 * repeats.BOOTSTRAP_LEVEL)
    table = Table(f"ATE RMSE / mode off (below 1: better than plain VIO; "
                  f"[{level_pct} % bootstrap interval over repeats])")
    cells = repeats.group_cells(records)
    ratios, columns, samples = {}, {}, {}
    for (row, col), group in cells.items():
        if row == "off" or ("off", col) not in cells:
            continue
        off_value, _, _ = repeats.cell_value(cells[("off", col)], ate_rmse)
        value, _, _ = repeats.cell_value(group, ate_rmse)
        if value is not None and math.isinf(value):
            text = "fail"
        elif value is None or not off_value or math.isinf(off_value):
            text = "n/a"
        else:
            pair = (repeats.run_values(group, ate_rmse),
                    repeats.run_values(cells[("off", col)], ate_rmse))
            text = fmt(value / off_value, 2) + repeats.interval_text(repeats.ratio_interval([pair]))
            ratios.setdefault((row, col[1]), []).append(value / off_value)
            samples.setdefault((row, col[1]), []).append(pair)
        table.set(row, col, text)
        columns.setdefault((row, col[1]), []).append(col)
    # One figure per level: the geometric mean over its sequences (ratios
    # multiply, so a 2x loss and a 2x gain cancel).
    for (row, level), cols in columns.items():
        if len(cols) < 2:
            continue
        got = ratios.get((row, level), [])
        text = "n/a"
        if got:
            text = fmt(repeats.geomean(got), 2)
            text += repeats.interval_text(repeats.ratio_interval(samples[(row, level)]))
        if 0 < len(got) < len(cols):
            text += f" ({len(cols) - len(got)} of {len(cols)} fail or n/a)"
        table.set(row, (GEOMEAN_COLUMN, level), text)
    return table


def failures_table(records):
    """Failed runs out of runs per cell ('1/3'; n/a runs count as runs)."""
    table = Table("Failed runs / runs (see the failure rule in --help; reasons under Notes)")
    for (row, col), group in repeats.group_cells(records).items():
        failed = sum(r["status"] == "fail" for r in group)
        table.set(row, col, f"{failed}/{len(group)}")
    return table


def init_time(rec):
    """summary.json time_to_initialize_s; +inf for a run that never
    initialized (-1 or "initialized": false); None if unknown."""
    summary = rec.get("summary") or {}
    value = rec.get("time_to_initialize_s")
    if summary.get("initialized") is False or (value is not None and value < 0):
        return math.inf
    return value


def init_time_table(records):
    """Median over repeats of the time to initialize; 'never' when most runs
    did not initialize. Cells without any figure are left out."""
    table = Table("Time to initialize [s] (median over repeats; never: did not initialize)")
    for (row, col), group in repeats.group_cells(records).items():
        values = [v for v in (init_time(r) for r in group) if v is not None]
        if not values:
            continue
        value = repeats.median(values)
        text = "never" if math.isinf(value) else fmt(value, 2)
        finite = [v for v in values if math.isfinite(v)]
        if len(group) > 1:
            never = len(values) - len(finite)
            spread = f"{min(finite):.2f}-{max(finite):.2f}, " if len(finite) > 1 else ""
            text += f" ({spread}{len(values)} runs" + (f", {never} never" if never else "") + ")"
        table.set(row, col, text)
    return table


ALL_LEVELS = "all levels"


def geomean_table(records):
    """Per mode and level (and over all levels), the geometric mean over
    sequences of the per-sequence median ATE RMSE, over the sequences whose
    median did not fail, with the 90 % bootstrap interval over sequences and
    repeats; failed sequences are counted beside it. Only where a mode has
    two or more sequences."""
    level_pct = round(100 * repeats.BOOTSTRAP_LEVEL)
    table = Table(f"ATE RMSE [m], geometric mean over sequences "
                  f"[{level_pct} % bootstrap interval] (failed sequences left out, counted)")
    groups = {}
    for (row, col), group in repeats.group_cells(records).items():
        if col[0] == GEOMEAN_COLUMN:
            continue
        values = repeats.run_values(group, ate_rmse)
        if not values:
            continue  # n/a: cannot be judged
        groups.setdefault((row, col[1]), []).append(values)
        groups.setdefault((row, ALL_LEVELS), []).append(values)
    levels = {level for (_, level) in groups if level != ALL_LEVELS}
    for (row, level), seqs in groups.items():
        if len(seqs) < 2 or (level == ALL_LEVELS and len(levels) < 2):
            continue
        point, interval, n_ok, n_failed = repeats.geomean_over_sequences(seqs)
        n_seq = n_ok + n_failed
        if point is None:
            text = f"fail ({n_failed} of {n_seq} seq failed)"
        else:
            text = fmt(point, 3) + repeats.interval_text(interval, 3)
            text += (f" ({n_ok} of {n_seq} seq, {n_failed} failed)" if n_failed
                     else f" ({n_seq} seq)")
        table.set(row, ("", level), text)
    return table


def build_tables(records, alignment):
    tables = {}
    cells = repeats.group_cells(records)
    ate = Table(f"ATE RMSE [m] ({ALIGNMENTS[alignment]})")
    pct = Table("ATE RMSE [% of path length]")
    for (row, col), group in cells.items():
        ate.set(row, col, repeats.describe(group, ate_rmse))
        pct.set(row, col, repeats.describe(group, ate_percent, digits=2))
    tables["ate"] = ate
    tables["ate_percent"] = pct
    ratio = ratio_to_off_table(records)
    if ratio.cells:
        tables["ate_ratio_to_off"] = ratio
    geo = geomean_table(records)
    if geo.cells:
        tables["ate_geomean"] = geo
    tables["failures"] = failures_table(records)
    init = init_time_table(records)
    if init.cells:
        tables["time_to_initialize"] = init
    masked = {k: [r for r in g if r["masks"]] for k, g in cells.items()}
    masked = {k: g for k, g in masked.items() if g}

    def mask_value(section, key):
        return lambda r: ((r["masks"] or {}).get(section) or {}).get(key)

    if any("dynamicity" in r["masks"] for g in masked.values() for r in g):
        auc = Table("ROC AUC of dynamicity D against motion masks")
        for (row, col), group in masked.items():
            auc.set(row, col, repeats.describe(group, mask_value("dynamicity", "auc"),
                                                      count_failures=False))
        tables["dynamicity_auc"] = auc
    if any("weights" in r["masks"] for g in masked.values() for r in g):
        wt = Table("Median feature weight, moving / static (dynamicity moving / static)")
        for (row, col), group in masked.items():
            if not any(r["masks"].get("weights") for r in group):
                wt.set(row, col, "n/a")
                continue
            parts = [repeats.cell_value(group, mask_value("weights", k), False)[0]
                     for k in ("median_weight_moving", "median_weight_static",
                               "median_dynamicity_moving", "median_dynamicity_static")]
            text = (f"{fmt(parts[0], 2)} / {fmt(parts[1], 2)}"
                    f" ({fmt(parts[2], 2)} / {fmt(parts[3], 2)})")
            if len(group) > 1:
                text += f" [median of {len(group)}]"
            wt.set(row, col, text)
        tables["weight_separation"] = wt
    return tables


def _safe(text):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "run"


def make_plots(out_dir, records, results, alignment):
    from . import plots

    pdir = os.path.join(out_dir, "plots")
    os.makedirs(pdir, exist_ok=True)
    used = set()
    curves = []
    for rec, res in zip(records, results):
        title = f'{rec["row"]} - {rec["sequence"]} {rec["level"]}'.strip()
        start = repeats.start_of(rec)
        if start:
            title += f" (start {start:g} s)"
        stem = _safe(f'{rec["sequence"]}_{rec["level"]}_{rec["row"]}' + (f"_start{start:g}" if start else ""))
        base, k = stem, 2
        while stem in used:
            stem, k = f"{base}_{k}", k + 1
        used.add(stem)
        rec["plots"] = []
        if res is not None and res.est_xyz is not None:
            f1 = os.path.join(pdir, f"{stem}_trajectory.png")
            f2 = os.path.join(pdir, f"{stem}_ate.png")
            t = f"{title}: ATE {res.ate_rmse:.3f} m" + ("" if res.ok else " (fail)")
            plots.plot_trajectory(f1, t, res.gt_xyz, res.est_xyz)
            plots.plot_ate_time(f2, t, res.t, res.ate_t)
            rec["plots"] += [os.path.relpath(f1, out_dir), os.path.relpath(f2, out_dir)]
        d = (rec["masks"] or {}).get("dynamicity")
        if d:
            curves.append((title, d["fpr"], d["tpr"], d["auc"]))
    entries = []
    for (row, (seq, level)), group in repeats.group_cells(records).items():
        judged = [r for r in group if r["status"] in ("ok", "fail")]
        if not judged:
            continue
        value, _, _ = repeats.cell_value(judged, ate_rmse)
        ok = value is not None and not math.isinf(value)
        entries.append({"row": row, "sequence": seq, "level": level,
                        "status": "ok" if ok else "fail", "ate_rmse": value if ok else None})
    if entries:
        plots.plot_ate_bars(os.path.join(pdir, "ate_by_level.png"), entries,
                            ALIGNMENTS[alignment])
    if curves:
        plots.plot_roc(os.path.join(pdir, "roc.png"), curves)


RUNS_CSV_COLUMNS = (
    "path", "mode", "sequence", "level", "layout", "scenario", "seed", "start_s", "initialized",
    "time_to_initialize_s", "resets", "status", "ate_rmse",
    "ate_mean", "ate_max", "ate_percent", "path_length", "n_est", "n_matched",
    "coverage", "pose_coverage", "rpe_trans_rmse", "rpe_rot_rmse_deg", "scale_error_percent", "dynamicity_auc",
    "median_weight_moving", "median_weight_static", "median_dynamicity_moving",
    "median_dynamicity_static", "weight_auc", "reason")


def runs_csv_row(r):
    t = r["trajectory"] or {}
    ate = t.get("ate") or {}
    m = r["masks"] or {}
    d = m.get("dynamicity") or {}
    w = m.get("weights") or {}
    values = {
        "path": r["path"], "mode": r["mode"], "sequence": r["sequence"],
        "level": r["level"], "layout": r["layout"], "scenario": r.get("scenario"),
        "seed": r["seed"], "start_s": repeats.start_of(r),
        "initialized": (r["summary"] or {}).get("initialized"),
        "time_to_initialize_s": r.get("time_to_initialize_s"),
        "resets": r.get("resets"),
        "status": r["status"], "ate_rmse": ate.get("rmse"), "ate_mean": ate.get("mean"),
        "ate_max": ate.get("max"), "ate_percent": t.get("ate_percent"),
        "path_length": t.get("path_length"), "n_est": t.get("n_est"),
        "n_matched": t.get("n_matched"), "coverage": t.get("coverage"),
        "pose_coverage": r.get("pose_coverage"),
        "rpe_trans_rmse": t.get("rpe_trans_rmse"),
        "rpe_rot_rmse_deg": t.get("rpe_rot_rmse_deg"),
        "scale_error_percent": t.get("scale_error_percent"), "dynamicity_auc": d.get("auc"),
        "median_weight_moving": w.get("median_weight_moving"),
        "median_weight_static": w.get("median_weight_static"),
        "median_dynamicity_moving": w.get("median_dynamicity_moving"),
        "median_dynamicity_static": w.get("median_dynamicity_static"),
        "weight_auc": w.get("weight_auc"), "reason": r["reason"],
    }
    out = []
    for c in RUNS_CSV_COLUMNS:
        v = values[c]
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            out.append("")
        elif isinstance(v, float):
            out.append(f"{v:.6g}")
        else:
            out.append(str(v))
    return out


def _json_clean(obj):
    """Replace NaN/inf by None so that results.json is strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_clean(v) for v in obj]
    return obj


def write_outputs(out_dir, records, tables, args):
    md = "\n".join(t.to_markdown() for t in tables.values())
    notes = [f'- {r["row"]}, {column_title((r["sequence"], r["level"]))}: '
             f'{r["status"]}: {r["reason"]}' for r in records if r["reason"]]
    if notes:
        md += "\nNotes:\n\n" + "\n".join(notes) + "\n"
    with open(os.path.join(out_dir, "table.md"), "w", encoding="utf-8") as f:
        f.write(md)
    with open(os.path.join(out_dir, "table.csv"), "w", encoding="utf-8") as f:
        f.write(tables["ate"].to_csv())
    with open(os.path.join(out_dir, "runs.csv"), "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(RUNS_CSV_COLUMNS)
        w.writerows(runs_csv_row(r) for r in records)
    results = {
        "alignment": {"method": args.align, "description": ALIGNMENTS[args.align],
                      "correct_scale": args.align == "sim3"},
        "settings": {"sync": args.sync, "max_dt": args.max_dt, "min_poses": args.min_poses,
                     "fail_ratio": args.fail_ratio, "min_coverage": args.min_coverage,
                     "skip_start_s": args.skip_start, "allow_resets": args.allow_resets,
                     "rpe_delta_m": args.rpe_delta,
                     "mask_tol_ms": args.mask_tol_ms, "gt": args.gt, "masks": args.masks},
        "runs": records,
        "tables": {k: t.grid() for k, t in tables.items()},
    }
    with open(os.path.join(out_dir, "results.json"), "w", encoding="utf-8") as f:
        json.dump(_json_clean(results), f, indent=2, default=str)
        f.write("\n")
    return md


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if not 0.0 <= args.min_coverage <= 1.0:
        parser.error("--min-coverage must be between 0 and 1")
    if not (args.skip_start >= 0.0 and math.isfinite(args.skip_start)):
        parser.error("--skip-start must be 0 or more seconds")
    if args.gt and not os.path.isfile(args.gt):
        error(f"{args.gt}: ground-truth file not found")
        return 1
    if args.masks and not os.path.isdir(args.masks):
        error(f"{args.masks}: mask folder not found")
        return 1
    gt_cache = GroundTruthCache()
    if args.gt:
        try:
            gt_cache.get(args.gt)
        except InputError as e:
            error(str(e))
            return 1
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        error(f"{args.out}: cannot create output folder: {e.strerror}")
        return 1

    records, results = [], []
    for path in expand_run_args(args.runs):
        try:
            rec, res = evaluate_run(path, args, gt_cache)
        except Exception as e:  # keep going over the other runs
            error(f"{path}: evaluation failed: {type(e).__name__}: {e}")
            rec = {"path": path, "mode": os.path.basename(path), "row": os.path.basename(path),
                   "sequence": "-", "level": "-", "layout": "", "seed": None,
                   "scenario": "", "pose_coverage": None, "resets": None,
                   "time_to_initialize_s": None,
                   "summary": {}, "ground_truth": None, "status": "n/a",
                   "reason": f"evaluation failed: {e}", "trajectory": None, "masks": None}
            res = None
        records.append(rec)
        results.append(res)

    disambiguate_rows(records)
    tables = build_tables(records, args.align)
    if not args.no_plots:
        try:
            make_plots(args.out, records, results, args.align)
        except Exception as e:  # plots are a bonus: never lose the numbers
            error(f"plotting failed: {type(e).__name__}: {e}")
    md = write_outputs(args.out, records, tables, args)
    sys.stdout.write(md)
    sys.stdout.flush()

    n_ok = sum(r["status"] == "ok" for r in records)
    n_fail = sum(r["status"] == "fail" for r in records)
    n_na = len(records) - n_ok - n_fail
    print(f"{PROG}: {len(records)} run(s): {n_ok} ok, {n_fail} fail, {n_na} n/a; "
          f"results in {args.out}", file=sys.stderr)
    evaluated = any(r["trajectory"] and r["trajectory"].get("ate") for r in records)
    if not evaluated:
        error("nothing could be evaluated")
        return 1
    return 0
