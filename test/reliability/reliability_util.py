"""Shared helpers of the reliability tests: simulator base bags (made once,
cached), fault injection and offline runs with their outputs read back."""
import bisect
import json
import math
import os
import shutil
import subprocess
import tempfile


def read_text(path):
    with open(path) as f:
        return f.read()


def read_json(path):
    with open(path) as f:
        return json.load(f)

OFFLINE = os.environ.get("E2VINS_OFFLINE", "")
SIM = os.environ.get("E2VINS_SIM_BIN", "")
FAULT_INJECT = os.environ.get("E2VINS_FAULT_INJECT", "")
CACHE = os.environ.get("E2VINS_RELIABILITY_CACHE", os.path.join(tempfile.gettempdir(), "e2vins_reliability_bags"))

# name -> simulator arguments. Without events unless the fault is about them:
# the events make generation and runs several times slower.
BASES = {
    "noev12": ["--duration", "12", "--no-events"],
    "noev6": ["--duration", "6", "--no-events"],
    "ev6": ["--duration", "6", "--event-rate", "100"],
}


def base_sequence(name):
    """Directory of a cached simulator sequence (sequence.bag, config/)."""
    out = os.path.join(CACHE, name)
    stamp = os.path.join(out, "made_by")
    key = "%s %d %s" % (SIM, int(os.path.getmtime(SIM)), " ".join(BASES[name]))
    if os.path.exists(stamp) and read_text(stamp) == key:
        return out
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(CACHE, exist_ok=True)
    subprocess.run([SIM, "--layout", "ecmd", "--level", "none", "--seed", "1", "--out", out] + BASES[name],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(stamp, "w") as f:
        f.write(key)
    return out


def read_tum(path):
    """(t, [tx ty tz qx qy qz qw]) rows of a TUM file, in file order, NaN
    kept: the raw file as the runner wrote it, which these tests judge
    (tools/evaluate's reader sorts, drops repeats and refuses NaN)."""
    rows = []
    for line in read_text(path).splitlines():
        fields = line.split()
        if fields and not line.startswith("#"):
            values = [float(v) for v in fields]
            rows.append((values[0], values[1:]))
    return rows


def read_vio(path):
    """(t_ns, [px py pz qw qx qy qz vx vy vz]) rows of a vio.csv in VINS-Fusion's
    layout: no header, integer nanoseconds, every value followed by a comma."""
    rows = []
    for number, line in enumerate(read_text(path).splitlines(), 1):
        fields = line.split(",")
        if len(fields) != 12 or fields[-1] != "":
            raise AssertionError("%s:%d: want 11 values each followed by ',', got %r" % (path, number, line))
        rows.append((int(fields[0]), [float(v) for v in fields[1:11]]))
    return rows


def distance_ratio(estimate, truth, t_from, t_to, max_step=0.3):
    """Distance travelled by the estimate over [t_from, t_to] divided by the
    truth's over the same steps. Only steps between consecutive poses less
    than max_step s apart count, so a reset (a new world frame, after a gap)
    adds nothing; the ratio is the estimate's scale, about 1 when it did not
    diverge. The truth is taken at the nearest stamp (IMU rate)."""
    stamps = [t for t, _ in truth]

    def truth_at(t):
        i = bisect.bisect_left(stamps, t)
        i = min(range(max(i - 1, 0), min(i + 1, len(stamps))), key=lambda k: abs(stamps[k] - t))
        return truth[i][1]

    travelled, true = 0.0, 0.0
    for (ta, pa), (tb, pb) in zip(estimate, estimate[1:]):
        if t_from <= ta and tb <= t_to and 0 < tb - ta < max_step:
            travelled += math.dist(pa[:3], pb[:3])
            true += math.dist(truth_at(ta)[:3], truth_at(tb)[:3])
    return travelled / true if true > 0 else float("nan")


def config_with(base_dir, work_dir, **overrides):
    """A copy of the base config (same calibration) with keys replaced."""
    src = os.path.join(base_dir, "config", "e2vins.yaml")
    os.makedirs(work_dir, exist_ok=True)
    for f in os.listdir(os.path.dirname(src)):
        if f != "e2vins.yaml":
            shutil.copy(os.path.join(os.path.dirname(src), f), work_dir)
    lines = read_text(src).splitlines()
    for key, value in overrides.items():
        lines = [l for l in lines if not l.startswith(key + ":")] + ["%s: %s" % (key, value)]
    path = os.path.join(work_dir, "e2vins.yaml")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def inject(base_dir, work_dir, faults, at=3.0):
    out = os.path.join(work_dir, "faulty.bag")
    manifest = os.path.join(work_dir, "manifest.json")
    subprocess.run([FAULT_INJECT, "--in", os.path.join(base_dir, "sequence.bag"), "--out", out,
                    "--fault", ",".join(faults), "--at", str(at), "--manifest", manifest],
                   check=True, stdout=subprocess.DEVNULL)
    return out, read_json(manifest)


class Run:
    """One offline run: exit code, stderr lines, summary.json, trajectory."""

    def __init__(self, config, bag, out_dir, positional_config=False):
        # positional_config: `e2vins_offline C.yaml ...` (VINS-Fusion's habit) instead of --config C.yaml
        config_args = [config] if positional_config else ["--config", config]
        proc = subprocess.run([OFFLINE] + config_args + ["--bag", bag, "--out", out_dir, "--quiet",
                                                         "--deterministic"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, universal_newlines=True, timeout=300)
        self.returncode = proc.returncode
        self.log = proc.stderr.splitlines()
        summary = os.path.join(out_dir, "summary.json")
        self.summary = read_json(summary) if os.path.exists(summary) else {}
        self.dropped = self.summary.get("dropped", {})
        trajectory = os.path.join(out_dir, "trajectory_tum.txt")
        self.trajectory_written = os.path.exists(trajectory)
        self.trajectory = read_tum(trajectory) if self.trajectory_written else []  # (t, [tx ty tz qx qy qz qw])
        self.vio_path = os.path.join(out_dir, "vio.csv")
        self.vio_written = os.path.exists(self.vio_path)

    def all_finite(self):
        return all(math.isfinite(v) for t, pose in self.trajectory for v in [t] + pose)

    def pose_times(self):
        return [t for t, _ in self.trajectory]

    def lines_with(self, text):
        return [l for l in self.log if text in l]
