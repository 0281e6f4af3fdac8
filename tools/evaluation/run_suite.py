"""`tools/run_suite`: run the offline runner over sequences x modes.

Standard library only, so it runs with any python3 >= 3.8.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

PROG = "run_suite"
MODES = ("off", "residual", "events")
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_OFFLINE = os.path.join(REPO, "build", "devel", "lib", "e2vins", "e2vins_offline")
EVALUATE = os.path.join(REPO, "tools", "evaluate")
DEFAULT_SIM = os.path.join(REPO, "tools", "e2vins_sim")
# e2vins_sim's --layout, --level and --scenario choices
SIM_LAYOUTS = ("ecmd", "viode")
SIM_LEVELS = ("none", "low", "mid", "high")
SIM_SCENARIOS = ("street", "movers_from_start", "junction_stop", "stop_and_go")
# Seeds below this tune the system, seeds from it on are held out to measure
# the targets (--tuning / --heldout).
HELDOUT_MIN_SEED = 1000
GT_NAMES = ("groundtruth.txt", "gt.txt")
# files the runner writes; removed before a run so that stale results of an
# earlier run can never be mistaken for the new one
RUN_OUTPUTS = ("trajectory_tum.txt", "summary.json", "weights.csv", "timing.csv",
               "runner.log")
RUN_OUTPUT_DIRS = ("dynamicity",)

DESCRIPTION = """\
Run e2vins_offline on every sequence x mode, then evaluate.

For each sequence folder SEQ (holding config/e2vins.yaml and sequence.bag,
optionally groundtruth.txt and masks/) and each mode it runs

  e2vins_offline --config SEQ/config/e2vins.yaml --bag SEQ/sequence.bag \\
      --out OUT/<seq name>/<mode> --mode <mode> --deterministic

with the runner's output in OUT/<seq name>/<mode>/runner.log. It links
SEQ/groundtruth.txt and SEQ/masks beside the runs (OUT/<seq name>/), and if a
run fails it writes a summary.json stub ("initialized": false) so that
tools/evaluate reports it as "fail". At the end it prints the evaluate
command, or runs it with --evaluate (results in OUT/eval).

With --repeats K every sequence x mode runs K times, repeat k (from 0)
starting k x --start-step seconds into the bag (--start), repeat 0 in
OUT/<seq name>/<mode> and the others in OUT/<seq name>/<mode>_r<k>. One
monocular run is one sample: a start one frame later publishes other frames
and finds other corners, and on our simulated sequences that alone changes
the ATE of mode off by up to 6x. tools/evaluate then shows the median and
range of each sequence x mode, and ratios between medians.

Generate and run: instead of (or besides) --sequences, --generate makes the
sequences with the simulator first, one per layout x scenario x level x seed
(--layouts, --scenarios, --levels, --seeds, --duration):

  tools/e2vins_sim --layout L --level V --seed N --duration D --scenario S \\
      --out DATA/<L>_<S>_<V>_s<N>

(DATA is --data, default OUT/data; simulator output in DATA/<name>/sim.log,
one progress line per sequence). A sequence folder that already has
sequence.bag and config/e2vins.yaml is kept, not made again. tools/evaluate
names its column "<L>_<S>_s<N> <V>", e.g. "ecmd_junction_stop_s1000 high".

Seed protocol: seeds below 1000 are for tuning, seeds from 1000 on are held
out to measure the targets. --heldout (implies --generate when --seeds is
given) refuses any seed below 1000, --tuning any seed from 1000 on; both also
check the seeds of --sequences (meta.json "seed", else the folder's s<N>)."""

EPILOG = """\
example:
  tools/run_suite --sequences data/ecmd_none_s1 data/ecmd_high_s1 \\
      --modes off,residual,events --out results --evaluate
  tools/run_suite --heldout --layouts ecmd,viode --levels none,high \\
      --scenarios street,movers_from_start,junction_stop --seeds 1000-1004 \\
      --duration 30 --repeats 3 --out results/heldout --evaluate

exit status: 0 if every run exited 0 (and evaluate succeeded with
--evaluate), 1 if some run, the generation of a sequence or the evaluation
failed, 2 on bad arguments (e.g. a missing runner or sequence file, or a
seed on the wrong side of the --heldout / --tuning split)."""


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=DESCRIPTION, epilog=EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sequences", nargs="+", default=[], metavar="DIR",
                   help="sequence folder(s), e.g. the simulator's output (or use --generate)")
    p.add_argument("--modes", default=",".join(MODES),
                   help="comma-separated dynamicity modes (default off,residual,events)")
    p.add_argument("--out", required=True, metavar="OUT", help="output folder")
    p.add_argument("--offline", default=DEFAULT_OFFLINE, metavar="PATH",
                   help=f"offline runner binary (default {os.path.relpath(DEFAULT_OFFLINE, REPO)} "
                        "in the repository)")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="runs in parallel (default 1). Each run keeps up to two cores busy (the "
                        "estimator has its own thread) and solves are cut at max_solver_time of wall "
                        "time, so more jobs than half the cores change the results")
    p.add_argument("--timeout", type=float, default=None, metavar="SEC",
                   help="kill a run after SEC seconds (default: no limit)")
    p.add_argument("--dump-dynamicity", action="store_true",
                   help="pass --dump-dynamicity <run>/dynamicity to the runner "
                        "(needed for the ROC AUC of the dynamicity maps)")
    p.add_argument("--runner-arg", action="append", default=[], metavar="ARG",
                   help="extra argument for the runner (repeatable)")
    p.add_argument("--repeats", type=int, default=1, metavar="K",
                   help="runs per sequence x mode, each starting --start-step later (default 1)")
    p.add_argument("--start-step", type=float, default=0.05, metavar="SEC",
                   help="start offset between repeats (default 0.05 s, one frame at 20 Hz)")
    p.add_argument("--skip-existing", action="store_true",
                   help="keep runs that already have a trajectory and a summary")
    p.add_argument("--evaluate", action="store_true",
                   help="run tools/evaluate on the results (into OUT/eval)")
    p.add_argument("--dry-run", action="store_true",
                   help="print the commands, run nothing")
    g = p.add_argument_group("generate the sequences with the simulator")
    g.add_argument("--generate", action="store_true",
                   help="make the sequences of --layouts x --scenarios x --levels x --seeds "
                        "that are missing, then run them")
    g.add_argument("--layouts", default="ecmd", metavar="L,..",
                   help=f"comma-separated, of {', '.join(SIM_LAYOUTS)} (default ecmd)")
    g.add_argument("--levels", default=",".join(SIM_LEVELS), metavar="V,..",
                   help=f"comma-separated, of {', '.join(SIM_LEVELS)} (default all)")
    g.add_argument("--scenarios", default="street", metavar="S,..",
                   help=f"comma-separated, of {', '.join(SIM_SCENARIOS)} (default street)")
    g.add_argument("--seeds", metavar="N,..",
                   help="seeds as a list and/or inclusive ranges, e.g. 1000-1004 or 3,7,10-12")
    g.add_argument("--duration", type=float, default=30.0, metavar="SEC",
                   help="sequence length (default 30 s)")
    g.add_argument("--data", metavar="DIR",
                   help="folder of the generated sequences (default OUT/data)")
    g.add_argument("--sim", default=DEFAULT_SIM, metavar="PATH",
                   help=f"simulator (default {os.path.relpath(DEFAULT_SIM, REPO)})")
    g.add_argument("--sim-arg", action="append", default=[], metavar="ARG",
                   help="extra argument for the simulator (repeatable), e.g. --sim-arg=--stereo")
    split = g.add_mutually_exclusive_group()
    split.add_argument("--heldout", action="store_true",
                       help=f"held-out protocol: refuse seeds below {HELDOUT_MIN_SEED} "
                            "(implies --generate with --seeds)")
    split.add_argument("--tuning", action="store_true",
                       help=f"tuning protocol: refuse seeds of {HELDOUT_MIN_SEED} and above "
                            "(implies --generate with --seeds)")
    return p


def error(msg):
    print(f"{PROG}: error: {msg}", file=sys.stderr)


def warn(msg):
    print(f"{PROG}: warning: {msg}", file=sys.stderr)


def hms(seconds):
    seconds = int(round(max(0.0, seconds)))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class Job:
    def __init__(self, seq_dir, seq_name, mode, out_dir, cmd, repeat=0, start=0.0):
        self.seq_dir, self.seq_name, self.mode = seq_dir, seq_name, mode
        self.repeat, self.start = repeat, start
        self.out_dir, self.cmd = out_dir, cmd
        self.rc = None
        self.seconds = 0.0
        self.note = ""
        self.proc = None

    @property
    def name(self):
        return f"{self.seq_name}/{self.mode}" + (f"_r{self.repeat}" if self.repeat else "")


def parse_seeds(text):
    """'1000-1004' / '3,7,10-12' -> [ints] in order, without repeats.
    Raises ValueError with the offending part."""
    seeds = []
    for part in (text or "").split(","):
        part = part.strip()
        if not part:
            continue
        m = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if not m:
            raise ValueError(f"--seeds: {part!r} is not a seed or a range such as 1000-1004")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise ValueError(f"--seeds: range {part!r} runs backwards")
        seeds.extend(range(lo, hi + 1))
    if not seeds:
        raise ValueError("--seeds: no seed given")
    return list(dict.fromkeys(seeds))


def parse_choices(text, choices, option):
    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in choices]
    if bad or not values:
        raise ValueError(f"{option}: unknown value(s) {', '.join(bad) or '(none)'}; "
                         f"choose from {', '.join(choices)}")
    return list(dict.fromkeys(values))


def sequence_folder_name(layout, scenario, level, seed):
    """<layout>_<scenario>_<level>_s<seed>, which tools/evaluate reads as
    sequence <layout>_<scenario>_s<seed>, level <level>."""
    return f"{layout}_{scenario}_{level}_s{seed}"


def split_problems(seeds, heldout=False, tuning=False):
    """Why the (seed, where) pairs break the --heldout / --tuning split ([] if
    they do not); where names the sequence, a seed of None is unknown."""
    if not (heldout or tuning):
        return []
    problems = []
    for seed, where in seeds:
        if seed is None:
            problems.append(f"{where}: seed unknown (no meta.json \"seed\", no s<N> in the "
                            f"name); --{'heldout' if heldout else 'tuning'} needs it")
        elif heldout and seed < HELDOUT_MIN_SEED:
            problems.append(f"{where}: seed {seed} is a tuning seed (< {HELDOUT_MIN_SEED}); "
                            f"--heldout takes seeds {HELDOUT_MIN_SEED} and above")
        elif tuning and seed >= HELDOUT_MIN_SEED:
            problems.append(f"{where}: seed {seed} is held out (>= {HELDOUT_MIN_SEED}); "
                            f"--tuning takes seeds below {HELDOUT_MIN_SEED}")
    return problems


def sequence_seed(seq_dir):
    """The seed of a sequence folder: meta.json "seed", else an s<N> token of
    its name, else None."""
    try:
        with open(os.path.join(seq_dir, "meta.json"), "r", encoding="utf-8") as f:
            seed = json.load(f).get("seed")
        if isinstance(seed, int) and not isinstance(seed, bool):
            return seed
    except (OSError, ValueError, AttributeError):
        pass
    name = os.path.basename(os.path.normpath(seq_dir))
    found = [int(t[1:]) for t in re.split(r"[_\-]", name) if re.fullmatch(r"s\d+", t)]
    return found[-1] if found else None


class Generation:
    """One sequence to make with the simulator (or kept: exists)."""

    def __init__(self, name, seq_dir, cmd):
        self.name, self.seq_dir, self.cmd = name, seq_dir, cmd
        self.exists = all(os.path.isfile(os.path.join(seq_dir, rel))
                          for rel in ("sequence.bag", os.path.join("config", "e2vins.yaml")))
        self.rc = None
        self.seconds = 0.0

    @property
    def log_path(self):
        return os.path.join(self.seq_dir, "sim.log")


def plan_generation(args, layouts, scenarios, levels, seeds):
    data = os.path.abspath(args.data or os.path.join(args.out, "data"))
    sim = os.path.abspath(args.sim)
    plan = []
    for layout in layouts:
        for scenario in scenarios:
            for level in levels:
                for seed in seeds:
                    name = sequence_folder_name(layout, scenario, level, seed)
                    seq_dir = os.path.join(data, name)
                    cmd = [sim, "--layout", layout, "--level", level, "--seed", str(seed),
                           "--duration", f"{args.duration:g}", "--scenario", scenario,
                           "--out", seq_dir] + list(args.sim_arg)
                    plan.append(Generation(name, seq_dir, cmd))
    return plan


def generate_sequences(plan, stream=sys.stderr):
    """Run the simulator for the missing sequences, one progress line each.
    Returns the failed Generation or None. A failed one loses its bag and
    config so that it is made again next time."""
    todo = [g for g in plan if not g.exists]
    start = time.monotonic()
    for k, gen in enumerate(todo, 1):
        os.makedirs(gen.seq_dir, exist_ok=True)
        if stream.isatty():
            stream.write(f"{PROG}: generating {k}/{len(todo)} {gen.name} ...")
            stream.flush()
        t0 = time.monotonic()
        with open(gen.log_path, "w", encoding="utf-8") as log:
            log.write("$ " + " ".join(gen.cmd) + "\n")
            log.flush()
            try:
                gen.rc = subprocess.call(gen.cmd, stdout=log, stderr=subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL)
            except OSError as e:
                gen.rc = 127
                log.write(f"cannot start {gen.cmd[0]}: {e.strerror}\n")
        gen.seconds = time.monotonic() - t0
        elapsed = time.monotonic() - start
        eta = elapsed / k * (len(todo) - k)
        if stream.isatty():
            stream.write("\r\033[K")
        if gen.rc != 0:
            for rel in ("sequence.bag", os.path.join("config", "e2vins.yaml")):
                p = os.path.join(gen.seq_dir, rel)
                if os.path.isfile(p):
                    os.remove(p)
            last = last_log_line(gen.log_path)
            stream.write(f"{PROG}: sequence {k}/{len(todo)} {gen.name}: FAILED (exit code "
                         f"{gen.rc}{': ' + last if last else ''}; log {gen.log_path})\n")
            stream.flush()
            return gen
        stream.write(f"{PROG}: sequence {k}/{len(todo)} {gen.name}: generated in "
                     f"{gen.seconds:.1f} s  elapsed {hms(elapsed)}  ETA {hms(eta)}\n")
        stream.flush()
    return None


def check_sequences(seq_dirs, pending=()):
    """(list of (abs dir, name), list of problems); folders in `pending` are
    yet to be generated and only checked for name clashes."""
    seqs, problems, names = [], [], {}
    pending = {os.path.abspath(d) for d in pending}
    for d in seq_dirs:
        d = os.path.abspath(d)
        name = os.path.basename(os.path.normpath(d))
        if d not in pending:
            if not os.path.isdir(d):
                problems.append(f"{d}: sequence folder not found")
                continue
            for rel in (os.path.join("config", "e2vins.yaml"), "sequence.bag"):
                if not os.path.isfile(os.path.join(d, rel)):
                    problems.append(f"{os.path.join(d, rel)}: not found")
        if name in names:
            problems.append(f"{d}: same folder name as {names[name]} "
                            "(the output folder would be shared)")
        names[name] = d
        seqs.append((d, name))
    return seqs, problems


def link_or_copy(src, dst):
    if os.path.lexists(dst):
        if os.path.islink(dst) and os.path.realpath(dst) == os.path.realpath(src):
            return
        if os.path.isdir(dst) and not os.path.islink(dst):
            shutil.rmtree(dst)
        else:
            os.remove(dst)
    try:
        os.symlink(os.path.abspath(src), dst)
    except OSError:
        if os.path.isdir(src):
            shutil.copytree(src, dst)
        else:
            shutil.copy2(src, dst)


def prepare_sequence_folder(seq_dir, seq_out):
    """Link ground truth and masks beside the runs."""
    os.makedirs(seq_out, exist_ok=True)
    gt = next((os.path.join(seq_dir, n) for n in GT_NAMES
               if os.path.isfile(os.path.join(seq_dir, n))), None)
    if gt:
        link_or_copy(gt, os.path.join(seq_out, "groundtruth.txt"))
    else:
        warn(f"{seq_dir}: no groundtruth.txt; evaluate will need --gt")
    masks = os.path.join(seq_dir, "masks")
    if os.path.isdir(masks):
        link_or_copy(masks, os.path.join(seq_out, "masks"))
    return gt, (masks if os.path.isdir(masks) else None)


def clean_run_folder(out_dir):
    for n in RUN_OUTPUTS:
        p = os.path.join(out_dir, n)
        if os.path.isfile(p) or os.path.islink(p):
            os.remove(p)
    for n in RUN_OUTPUT_DIRS:
        p = os.path.join(out_dir, n)
        if os.path.isdir(p) and not os.path.islink(p):
            shutil.rmtree(p)


def last_log_line(path):
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as f:
            lines = [ln.strip() for ln in f if ln.strip() and not ln.startswith("$ ")]
        return lines[-1][:200] if lines else ""
    except OSError:
        return ""


def finish_summary(job):
    """Make sure the run folder has a summary.json that tells its fate."""
    path = os.path.join(job.out_dir, "summary.json")
    summary = {}
    if os.path.isfile(path):
        try:
            with open(path, "r", encoding="utf-8") as f:
                summary = json.load(f)
            if not isinstance(summary, dict):
                summary = {}
        except (OSError, ValueError):
            summary = {}
    existed = bool(summary)
    summary.setdefault("mode", job.mode)
    summary.setdefault("sequence", job.seq_name)
    summary.setdefault("start_s", job.start)  # a failed repeat still shares its cell
    if job.rc != 0:
        summary["runner_exit_code"] = job.rc
        last = last_log_line(os.path.join(job.out_dir, "runner.log"))
        if job.rc > 0 and last:      # plain non-zero exit: the log says why
            summary["runner_error"] = last
        else:                        # timeout, signal, could not start
            summary["runner_error"] = f"{job.note}: {last}" if last else job.note
        if not existed:
            summary["initialized"] = False
    if not existed:
        summary["written_by"] = PROG
    if not existed or job.rc != 0:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(summary, f, indent=2)
            f.write("\n")


class Runner:
    def __init__(self, timeout):
        self.timeout = timeout
        self.lock = threading.Lock()
        self.procs = set()
        self.stopping = False

    def run(self, job):
        start = time.monotonic()
        os.makedirs(job.out_dir, exist_ok=True)
        clean_run_folder(job.out_dir)
        log_path = os.path.join(job.out_dir, "runner.log")
        with open(log_path, "w", encoding="utf-8") as log:
            log.write("$ " + " ".join(job.cmd) + "\n")
            log.flush()
            try:
                with self.lock:
                    if self.stopping:
                        job.rc, job.note = -1, "interrupted"
                        return job
                    job.proc = subprocess.Popen(job.cmd, stdout=log, stderr=subprocess.STDOUT,
                                                stdin=subprocess.DEVNULL)
                    self.procs.add(job.proc)
                try:
                    job.rc = job.proc.wait(timeout=self.timeout)
                except subprocess.TimeoutExpired:
                    job.proc.kill()
                    job.proc.wait()
                    job.rc, job.note = -9, f"killed after the {self.timeout:g} s timeout"
            except OSError as e:
                job.rc, job.note = 127, f"cannot start {job.cmd[0]}: {e.strerror}"
            finally:
                with self.lock:
                    self.procs.discard(job.proc)
        job.seconds = time.monotonic() - start
        if job.rc != 0 and not job.note:
            job.note = (f"killed by signal {-job.rc}" if job.rc < 0
                        else f"exit code {job.rc}")
        try:
            finish_summary(job)
        except OSError as e:
            warn(f"{job.out_dir}: cannot write summary.json: {e.strerror}")
        return job

    def stop_all(self):
        with self.lock:
            self.stopping = True
            for p in list(self.procs):
                if p.poll() is None:
                    p.terminate()


class Progress:
    """k/N, elapsed, ETA; a redrawn bar on a terminal, plain lines otherwise."""

    def __init__(self, total, stream=sys.stderr):
        self.total, self.done = total, 0
        self.start = time.monotonic()
        self.stream = stream
        self.tty = stream.isatty()

    def _status(self, running=""):
        elapsed = time.monotonic() - self.start
        eta = (elapsed / self.done * (self.total - self.done)) if self.done else None
        width = 24
        fill = int(width * self.done / max(1, self.total))
        bar = "#" * fill + "-" * (width - fill)
        text = (f"[{bar}] {self.done}/{self.total}  elapsed {hms(elapsed)}  "
                f"ETA {hms(eta) if eta is not None else '--:--'}")
        if running:
            text += f"  running: {running}"
        return text

    def redraw(self, running=""):
        if self.tty:
            cols = shutil.get_terminal_size((100, 20)).columns
            self.stream.write("\r\033[K" + self._status(running)[: cols - 1])
            self.stream.flush()

    def finished(self, job):
        self.done += 1
        verdict = "ok" if job.rc == 0 else f"FAILED ({job.note})"
        line = f"{self._status()}  {job.name}: {verdict} in {job.seconds:.1f} s"
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(line + "\n")
        self.stream.flush()


def parse_modes(text):
    modes = [m.strip() for m in text.split(",") if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        raise ValueError(f"--modes: unknown mode(s) {', '.join(bad) or '(none)'}; "
                         f"choose from {', '.join(MODES)}")
    return list(dict.fromkeys(modes))


def make_jobs(seqs, modes, args):
    offline = os.path.abspath(args.offline)
    jobs = []
    for seq_dir, name in seqs:
        for mode in modes:
            for k in range(args.repeats):
                folder = mode if k == 0 else f"{mode}_r{k}"
                out_dir = os.path.join(os.path.abspath(args.out), name, folder)
                cmd = [offline,
                       "--config", os.path.join(seq_dir, "config", "e2vins.yaml"),
                       "--bag", os.path.join(seq_dir, "sequence.bag"),
                       "--out", out_dir, "--mode", mode, "--deterministic"]
                start = float(f"{k * args.start_step:.6g}")
                if k:
                    cmd += ["--start", f"{start:g}"]
                # Only mode events runs the event front end, so only it has maps.
                if args.dump_dynamicity and mode == "events":
                    cmd += ["--dump-dynamicity", os.path.join(out_dir, "dynamicity")]
                cmd += list(args.runner_arg)
                jobs.append(Job(seq_dir, name, mode, out_dir, cmd, k, start))
    return jobs


def evaluate_command(args, jobs, masks_dirs):
    out = os.path.abspath(args.out)
    cmd = [EVALUATE, "--out", os.path.join(out, "eval")]
    if len(masks_dirs) == 1 and len({j.seq_name for j in jobs}) == 1:
        cmd += ["--masks", masks_dirs[0]]
    cmd += [j.out_dir for j in jobs]
    return cmd


def shell_quote(args):
    import shlex
    return " ".join(shlex.quote(a) for a in args)


def generation_plan(args):
    """(plan or [], problems) from the generation options."""
    generate = args.generate or ((args.heldout or args.tuning) and args.seeds is not None)
    if not generate:
        if args.seeds is not None:
            return [], ["--seeds needs --generate (or --heldout / --tuning)"]
        return [], []
    if args.seeds is None:
        return [], ["--generate needs --seeds, e.g. --seeds 1000-1004"]
    try:
        seeds = parse_seeds(args.seeds)
        layouts = parse_choices(args.layouts, SIM_LAYOUTS, "--layouts")
        levels = parse_choices(args.levels, SIM_LEVELS, "--levels")
        scenarios = parse_choices(args.scenarios, SIM_SCENARIOS, "--scenarios")
    except ValueError as e:
        return [], [str(e)]
    if not args.duration > 0:
        return [], ["--duration must be above 0 seconds"]
    problems = split_problems([(n, f"--seeds {n}") for n in seeds], args.heldout, args.tuning)
    if problems:
        return [], problems
    return plan_generation(args, layouts, scenarios, levels, seeds), []


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        modes = parse_modes(args.modes)
    except ValueError as e:
        error(str(e))
        return 2
    if args.jobs < 1:
        error("--jobs must be at least 1")
        return 2
    if args.repeats < 1:
        error("--repeats must be at least 1")
        return 2
    if args.repeats > 1 and not args.start_step > 0:
        error("--start-step must be above 0 with --repeats")
        return 2
    plan, problems = generation_plan(args)
    if not problems and not plan and not args.sequences:
        problems = ["give --sequences DIR.. or --generate (--heldout / --tuning) with --seeds"]
    problems += split_problems([(sequence_seed(d), d) for d in args.sequences],
                               args.heldout, args.tuning)
    if problems:
        for p in problems:
            error(p)
        return 2
    pending = [g.seq_dir for g in plan if not g.exists]
    seqs, problems = check_sequences(list(args.sequences) + [g.seq_dir for g in plan], pending)
    if not (os.path.isfile(args.offline) and os.access(args.offline, os.X_OK)):
        problems.insert(0, f"offline runner not found or not executable: {args.offline} "
                           "(build the package first, e.g. `make`, or pass --offline PATH)")
    if pending and not (os.path.isfile(args.sim) and os.access(args.sim, os.X_OK)):
        problems.insert(0, f"simulator not found or not executable: {args.sim} (pass --sim PATH)")
    if problems:
        for p in problems:
            error(p)
        if not args.dry_run:
            return 2
    jobs = make_jobs(seqs, modes, args)
    if args.dry_run:
        for g in plan:
            if not g.exists:
                print(shell_quote(g.cmd))
        for j in jobs:
            print(shell_quote(j.cmd))
        print(shell_quote(evaluate_command(args, jobs, [])))
        return 0 if not problems else 2

    if len(pending) < len(plan):
        print(f"{PROG}: {len(plan) - len(pending)} of {len(plan)} sequence(s) exist, kept",
              file=sys.stderr)
    if pending:
        try:
            failed_gen = generate_sequences(plan)
        except KeyboardInterrupt:
            error("interrupted while generating the sequences")
            return 130
        if failed_gen is not None:
            error(f"{failed_gen.name}: the simulator failed; nothing was run")
            return 1
        seqs, problems = check_sequences([d for d, _ in seqs])
        if problems:
            for p in problems:
                error(p)
            return 1

    masks_dirs = []
    for seq_dir, name in seqs:
        _gt, masks = prepare_sequence_folder(seq_dir, os.path.join(os.path.abspath(args.out), name))
        if masks:
            masks_dirs.append(masks)

    todo = []
    for j in jobs:
        if args.skip_existing and all(os.path.isfile(os.path.join(j.out_dir, n))
                                      for n in ("trajectory_tum.txt", "summary.json")):
            print(f"{PROG}: {j.name}: kept existing results", file=sys.stderr)
            j.rc = 0
            continue
        todo.append(j)

    runner = Runner(args.timeout)
    progress = Progress(len(todo))
    times = f" x {args.repeats} repeats" if args.repeats > 1 else ""
    print(f"{PROG}: {len(todo)} run(s) of {len(seqs)} sequence(s) x {len(modes)} mode(s){times}, "
          f"{args.jobs} at a time", file=sys.stderr)
    try:
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            pending = {pool.submit(runner.run, j): j for j in todo}
            while pending:
                running = ", ".join(j.name for j in pending.values()
                                    if j.proc is not None and j.rc is None)
                progress.redraw(running)
                done, _ = wait(list(pending), timeout=1.0, return_when=FIRST_COMPLETED)
                for fut in done:
                    job = pending.pop(fut)
                    try:
                        fut.result()
                    except Exception as e:  # a bug here must not lose the suite
                        job.rc, job.note = -1, f"{type(e).__name__}: {e}"
                    progress.finished(job)
    except KeyboardInterrupt:
        runner.stop_all()
        error("interrupted; runs in progress were stopped")
        return 130

    failed = [j for j in jobs if j.rc != 0]
    print(f"{PROG}: {len(jobs) - len(failed)}/{len(jobs)} run(s) ok"
          + (f"; failed: {', '.join(j.name for j in failed)}" if failed else ""),
          file=sys.stderr)
    cmd = evaluate_command(args, jobs, masks_dirs)
    if not args.evaluate:
        print("evaluate with:")
        print("  " + shell_quote(cmd))
        return 1 if failed else 0
    print(f"{PROG}: {shell_quote(cmd)}", file=sys.stderr)
    sys.stdout.flush()
    rc = subprocess.call(cmd)
    return 1 if (failed or rc != 0) else 0


if __name__ == "__main__":
    sys.exit(main())
