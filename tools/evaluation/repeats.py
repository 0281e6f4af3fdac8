"""Repeats: several runs of one sequence and mode that differ only in where
they start in the bag (summary.json "start_s", tools/run_suite --repeats).

A monocular VIO run is one sample: starting one frame later changes which
frames are published and which corners are found, and the ATE of mode off
alone can change by a factor of 6 on our simulated sequences (mostly through
a scale error of 1-2 %). A table cell over repeats gives the median, the
range and the number of failures, ratios are taken between medians, and a
bootstrap interval tells a ratio's gap to a target from the noise.
"""

import math
import random


def start_of(rec):
    """The run's start offset in the bag [s], or None if unknown."""
    value = (rec.get("summary") or {}).get("start_s")
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def are_repeats(group):
    """Whether the runs of one table cell are repeats (all start offsets known
    and distinct) rather than runs that need telling apart."""
    starts = [start_of(r) for r in group]
    return len(group) > 1 and None not in starts and len(set(starts)) == len(starts)


def group_cells(records):
    """{(row, (sequence, level)): [records]} in input order."""
    cells = {}
    for r in records:
        cells.setdefault((r["row"], (r["sequence"], r["level"])), []).append(r)
    return cells


def median(values):
    """Median; a failure counts as +inf (so most runs failing makes it inf)."""
    vals = sorted(values)
    if not vals:
        return None
    mid = len(vals) // 2
    if len(vals) % 2:
        return vals[mid]
    lo, hi = vals[mid - 1], vals[mid]
    return math.inf if math.isinf(hi) else 0.5 * (lo + hi)


def cell_value(group, value_of, count_failures=True):
    """Median over the group of value_of(rec) (None: n/a, skipped), failed runs
    as +inf unless count_failures is False (for figures that stay meaningful
    in a failed run, e.g. the AUC of its maps). Returns (median or None,
    [finite values], number failed)."""
    values, failed = [], 0
    for r in group:
        if count_failures and r["status"] == "fail":
            failed += 1
            values.append(math.inf)
            continue
        v = value_of(r)
        if v is not None and math.isfinite(v):
            values.append(v)
    finite = [v for v in values if math.isfinite(v)]
    return median(values), finite, failed


def describe(group, value_of, digits=3, count_failures=True):
    """Cell text: the value of a single run, or for repeats
    'median (min-max, n runs[, k fail])'."""
    value, finite, failed = cell_value(group, value_of, count_failures)
    if len(group) == 1:
        if failed:
            return "fail"
        return "n/a" if value is None else f"{value:.{digits}f}"
    if value is None:
        return "n/a"
    head = "fail" if math.isinf(value) else f"{value:.{digits}f}"
    if len(finite) > 1:
        spread = f"{min(finite):.{digits}f}-{max(finite):.{digits}f}, "
    else:
        spread = "".join(f"{v:.{digits}f}, " for v in finite)
    tail = f", {failed} fail" if failed else ""
    return f"{head} ({spread}{len(group)} runs{tail})"


# A ratio of medians over a handful of repeats is itself noisy: the ratio
# table adds a bootstrap interval so that a gap to a target can be told from
# the noise of the runs.
BOOTSTRAP_MIN_RUNS = 3
BOOTSTRAP_DRAWS = 2000
BOOTSTRAP_LEVEL = 0.90


def run_values(group, value_of):
    """The group's values with failed runs as +inf (n/a runs left out)."""
    _, finite, failed = cell_value(group, value_of)
    return finite + [math.inf] * failed


def _ratio(num, den):
    if math.isinf(den):
        return math.nan if math.isinf(num) else 0.0
    return num / den if den > 0 else math.nan


def geomean(ratios):
    """Geometric mean; a failure on one side (ratio inf or 0) decides it,
    failures on both sides leave it undefined (NaN)."""
    if any(math.isnan(r) for r in ratios):
        return math.nan
    worse, better = any(math.isinf(r) for r in ratios), any(r == 0 for r in ratios)
    if worse or better:
        return math.nan if worse and better else (math.inf if worse else 0.0)
    return math.exp(sum(math.log(r) for r in ratios) / len(ratios))


def ratio_interval(pairs, draws=BOOTSTRAP_DRAWS, level=BOOTSTRAP_LEVEL, seed=1):
    """Central `level` bootstrap interval of the geometric mean over `pairs`
    of median(numerator values) / median(denominator values) (for one pair:
    that ratio). Each pair is (numerator values, denominator values), the
    runs of one sequence in two modes, each resampled with replacement; +inf
    stands for a failed run. None if a list has fewer than
    BOOTSTRAP_MIN_RUNS values. Deterministic for a given seed."""
    if not pairs or any(len(v) < BOOTSTRAP_MIN_RUNS for pair in pairs for v in pair):
        return None
    rng = random.Random(seed)
    stats = []
    for _ in range(draws):
        ratios = [_ratio(median(rng.choices(num, k=len(num))), median(rng.choices(den, k=len(den))))
                  for num, den in pairs]
        stat = geomean(ratios)
        if not math.isnan(stat):
            stats.append(stat)
    if not stats:
        return None
    stats.sort()
    tail = (1.0 - level) / 2.0
    lo = stats[int(math.floor(tail * (len(stats) - 1)))]
    hi = stats[int(math.ceil((1.0 - tail) * (len(stats) - 1)))]
    return lo, hi


def interval_text(interval, digits=2):
    """' [lo-hi]' (a bound that is a failure reads 'fail'), '' for None."""
    if interval is None:
        return ""
    lo, hi = (("fail" if math.isinf(v) else f"{v:.{digits}f}") for v in interval)
    return f" [{lo}-{hi}]"


def geomean_over_sequences(sequences, draws=BOOTSTRAP_DRAWS, level=BOOTSTRAP_LEVEL, seed=1):
    """Geometric mean over sequences of their median (each sequence a list of
    run values, +inf for a failed run), over the sequences whose median did
    not fail. Returns (geometric mean or None if all failed, bootstrap
    interval or None, sequences used, sequences failed). The central `level`
    interval resamples the sequences and, within each, its runs, with
    replacement; it needs BOOTSTRAP_MIN_RUNS sequences or more.
    Deterministic for a given seed."""
    def stat(seqs):
        medians = [median(v) for v in seqs if v]
        ok = [m for m in medians if m is not None and math.isfinite(m)]
        return (geomean(ok) if ok else None), len(ok), len(medians) - len(ok)

    sequences = [list(v) for v in sequences if v]
    point, n_ok, n_failed = stat(sequences)
    if point is None or len(sequences) < BOOTSTRAP_MIN_RUNS:
        return point, None, n_ok, n_failed
    rng = random.Random(seed)
    stats = []
    for _ in range(draws):
        drawn = [sequences[rng.randrange(len(sequences))] for _ in sequences]
        value, _, _ = stat([rng.choices(v, k=len(v)) for v in drawn])
        if value is not None and not math.isnan(value):
            stats.append(value)
    if not stats:
        return point, None, n_ok, n_failed
    stats.sort()
    tail = (1.0 - level) / 2.0
    lo = stats[int(math.floor(tail * (len(stats) - 1)))]
    hi = stats[int(math.ceil((1.0 - tail) * (len(stats) - 1)))]
    return point, (lo, hi), n_ok, n_failed
