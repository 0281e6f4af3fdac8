"""Run folders: what they contain, how they are labelled, where their ground
truth and motion masks are.

A run folder holds `trajectory_tum.txt` and optionally `summary.json`,
`weights.csv` and `dynamicity/`. Labels come from summary.json ("mode",
"sequence", "level", "layout", "seed", "scenario") and otherwise from the
folder names, e.g. `<out>/<layout>_<level>_s<seed>/<mode>`,
`<out>/<layout>_<scenario>_<level>_s<seed>/<mode>` (tools/run_suite
--generate) or `<sequence>_<mode>`. The level has a column of its own; the
rest of the name, scenario and seed included, names the sequence
(`ecmd_junction_stop_high_s1000` -> sequence `ecmd_junction_stop_s1000`,
level `high`).
"""

import json
import os
import re
from dataclasses import dataclass, field

KNOWN_MODES = ("off", "residual", "events")
KNOWN_LEVELS = ("none", "low", "mid", "high")
KNOWN_LAYOUTS = ("ecmd", "viode", "sim", "euroc")
# e2vins_sim --scenario; recognized right after the layout
KNOWN_SCENARIOS = ("street", "movers_from_start", "junction_stop", "stop_and_go")

TRAJECTORY_FILE = "trajectory_tum.txt"
SUMMARY_FILE = "summary.json"
WEIGHTS_FILE = "weights.csv"
DYNAMICITY_DIR = "dynamicity"
GT_NAMES = ("groundtruth.txt", "gt.txt")
MASKS_DIR = "masks"

_SEED_RE = re.compile(r"^s(\d+)$")


@dataclass
class RunInfo:
    path: str
    mode: str = ""
    sequence: str = ""
    level: str = ""
    layout: str = ""
    scenario: str = ""
    seed: object = None
    summary: dict = field(default_factory=dict)
    gt_path: str = ""
    masks_dir: str = ""
    notes: list = field(default_factory=list)

    @property
    def trajectory_path(self):
        return os.path.join(self.path, TRAJECTORY_FILE)

    @property
    def weights_path(self):
        return os.path.join(self.path, WEIGHTS_FILE)

    @property
    def dynamicity_dir(self):
        return os.path.join(self.path, DYNAMICITY_DIR)

    @property
    def column(self):
        """(sequence, level) key of the table column."""
        return (self.sequence or "-", self.level or "-")


def _is_run_dir(path):
    return (os.path.isfile(os.path.join(path, TRAJECTORY_FILE))
            or os.path.isfile(os.path.join(path, SUMMARY_FILE)))


def expand_run_args(paths, max_depth=3):
    """Return the run folders named on the command line.

    A folder that is itself a run is kept as is. A folder without a
    trajectory or summary but with run folders below it (e.g. the output of
    run_suite) is replaced by those, up to max_depth levels down. Anything
    else is kept so that it is reported as a failed run, not dropped silently.
    """
    result = []
    for p in paths:
        p = os.path.normpath(p)
        if not os.path.isdir(p) or _is_run_dir(p):
            result.append(p)
            continue
        found = []
        for root, dirs, _files in os.walk(p):
            depth = os.path.relpath(root, p).count(os.sep) + 1
            dirs.sort()
            if root != p and _is_run_dir(root):
                found.append(root)
                dirs[:] = []
                continue
            # dynamicity/ and masks/ folders are data, not runs
            dirs[:] = [d for d in dirs if d not in (DYNAMICITY_DIR, MASKS_DIR)]
            if depth >= max_depth:
                dirs[:] = []
        result.extend(found if found else [p])
    # keep order, drop repeats
    seen = set()
    unique = []
    for p in result:
        key = os.path.realpath(p)
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique


def parse_name(name):
    """Split a folder name such as `ecmd_high_s3`, `city_day_3_high` or
    `ecmd_mid_s1_events` into its parts. Returns a dict with keys sequence,
    level, layout, scenario, seed, mode (missing parts are empty / None); the
    scenario (KNOWN_SCENARIOS, right after a known layout) stays part of the
    sequence name: `ecmd_junction_stop_high_s1000` is sequence
    `ecmd_junction_stop_s1000`, level `high`, scenario `junction_stop`."""
    tokens = [t for t in re.split(r"[_\-]", name) if t]
    out = {"sequence": "", "level": "", "layout": "", "scenario": "", "seed": None,
           "mode": ""}
    if len(tokens) > 1 and tokens[-1] in KNOWN_MODES:
        out["mode"] = tokens.pop()
    rest = []
    for i, tok in enumerate(tokens):
        low = tok.lower()
        m = _SEED_RE.match(low)
        if low in KNOWN_LEVELS and not out["level"]:
            out["level"] = low
            # VIODE bags are named 0_none, 1_low, 2_mid, 3_high
            if rest and rest[-1].isdigit() and len(rest[-1]) == 1:
                rest.pop()
        elif m and out["seed"] is None:
            out["seed"] = int(m.group(1))
            rest.append(tok)
        else:
            rest.append(tok)
    if rest and rest[0].lower() in KNOWN_LAYOUTS:
        out["layout"] = rest[0].lower()
        after = [t.lower() for t in rest[1:]]
        for scenario in sorted(KNOWN_SCENARIOS, key=len, reverse=True):
            words = scenario.split("_")
            if after[:len(words)] == words:
                out["scenario"] = scenario
                break
    out["sequence"] = "_".join(rest)
    return out


def _strip_level(sequence, level):
    """Remove the level token from a sequence name (it has its own column)."""
    if not sequence or not level:
        return sequence
    parsed = parse_name(sequence)
    if parsed["level"] == level and parsed["sequence"]:
        return parsed["sequence"]
    return sequence


def read_summary(path):
    """summary.json as a dict ({} if absent). Raises ValueError if broken."""
    fname = os.path.join(path, SUMMARY_FILE)
    if not os.path.isfile(fname):
        return {}
    with open(fname, "r", encoding="utf-8") as f:
        try:
            data = json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{fname}:{e.lineno}: invalid JSON: {e.msg}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{fname}: expected a JSON object")
    return data


def find_beside(run_path, names, want_dir=False):
    """First of `names` inside the run folder, else in its parent folder."""
    for folder in (run_path, os.path.dirname(os.path.abspath(run_path))):
        for n in names:
            cand = os.path.join(folder, n)
            if (os.path.isdir(cand) if want_dir else os.path.isfile(cand)):
                return cand
    return ""


def describe_run(path, gt=None, masks=None):
    """Build the RunInfo of one run folder (never raises for bad content;
    problems are recorded in .notes)."""
    info = RunInfo(path=path)
    try:
        info.summary = read_summary(path) if os.path.isdir(path) else {}
    except (ValueError, OSError) as e:
        info.notes.append(str(e))
        info.summary = {}
    s = info.summary

    name = os.path.basename(os.path.abspath(path))
    parent = os.path.basename(os.path.dirname(os.path.abspath(path)))
    own = parse_name(name)
    above = parse_name(parent)
    if own["mode"]:
        # flat layout: <sequence>_<mode>
        mode_guess, seq_parts = own["mode"], own
    elif name not in KNOWN_MODES and own["level"] and not above["level"]:
        # the run folder is named after the sequence itself
        mode_guess, seq_parts = name, own
    else:
        # nested layout: <sequence>/<mode>
        mode_guess, seq_parts = name, above

    if s.get("sequence"):
        # the summary's sequence name may carry level, layout and seed itself
        named = parse_name(str(s["sequence"]))
        seq_parts = {k: (named[k] if named[k] not in ("", None) else seq_parts[k])
                     for k in named}
        seq_parts["sequence"] = str(s["sequence"])
    info.mode = str(s.get("mode") or mode_guess)
    info.level = str(s.get("level") or seq_parts["level"] or "").lower()
    info.sequence = _strip_level(seq_parts["sequence"] or "", info.level)
    info.layout = str(s.get("layout") or seq_parts["layout"] or "")
    info.scenario = str(s.get("scenario") or seq_parts["scenario"] or "")
    info.seed = s.get("seed", seq_parts["seed"])

    info.gt_path = gt if gt else find_beside(path, GT_NAMES)
    info.masks_dir = masks if masks else find_beside(path, (MASKS_DIR,), True)
    return info
