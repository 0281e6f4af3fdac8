"""`tools/run_suite`: run the offline runner over sequences x modes.

Standard library only, so it runs with any python3 >= 3.8.
"""

import argparse
import json
import os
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
range of each sequence x mode, and ratios between medians."""

EPILOG = """\
example:
  tools/run_suite --sequences data/ecmd_none_s1 data/ecmd_high_s1 \\
      --modes off,residual,events --out results --evaluate

exit status: 0 if every run exited 0 (and evaluate succeeded with
--evaluate), 1 if some run or the evaluation failed, 2 on bad arguments
(e.g. a missing runner or sequence file)."""


def build_parser():
    p = argparse.ArgumentParser(prog=PROG, description=DESCRIPTION, epilog=EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sequences", nargs="+", required=True, metavar="DIR",
                   help="sequence folder(s), e.g. the simulator's output")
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


def check_sequences(seq_dirs):
    """(list of (abs dir, name), list of problems)."""
    seqs, problems, names = [], [], {}
    for d in seq_dirs:
        d = os.path.abspath(d)
        name = os.path.basename(os.path.normpath(d))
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
    seqs, problems = check_sequences(args.sequences)
    if not (os.path.isfile(args.offline) and os.access(args.offline, os.X_OK)):
        problems.insert(0, f"offline runner not found or not executable: {args.offline} "
                           "(build the package first, e.g. `make`, or pass --offline PATH)")
    if problems:
        for p in problems:
            error(p)
        if not args.dry_run:
            return 2
    jobs = make_jobs(seqs, modes, args)
    if args.dry_run:
        for j in jobs:
            print(shell_quote(j.cmd))
        print(shell_quote(evaluate_command(args, jobs, [])))
        return 0 if not problems else 2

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
