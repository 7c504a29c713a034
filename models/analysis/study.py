"""Running many variants of one parameter set in parallel processes, with one progress bar.

A variant is a name and a dict of overrides ``{section: {key: value}}`` applied to a base
:class:`DriveParameters`. Each runs in its own process; a failing variant is reported by name with its
error, and the others still complete.
"""
from __future__ import annotations

import multiprocessing
import os
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass


@dataclass
class VariantOutcome:
    name: str
    overrides: dict
    result: object = None  # SimulationResult
    error: str = ""

    @property
    def ok(self):
        return self.result is not None and not self.error


def _run_one(args):
    name, base, overrides, solver = args
    from ..simulate import SimulationDiverged, simulate
    from .damper_commissioning import commissioned
    try:
        params = commissioned(base.replace(**overrides))  # an active damper set to this variant's drive
        return VariantOutcome(name, overrides, simulate(params, solver, progress=False))
    except SimulationDiverged as exc:
        return VariantOutcome(name, overrides, exc.result, str(exc))
    except Exception as exc:  # reported by name; the study goes on
        return VariantOutcome(name, overrides, None, f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=3)}")


class StudyProgress:
    """One progress line for a whole study: variants done of total, elapsed and estimated time left (from the
    recent rate, ``models.results.TimeLeft``: the workers' start and the kernels' loading drop out of it)."""

    def __init__(self, label, total, stream=None, enabled=True, clock=time.perf_counter):
        from ..results import TimeLeft
        self.label, self.total, self.enabled = label, total, enabled
        self.stream = stream or sys.stderr
        self.clock = clock
        self.start = clock()
        self.left = TimeLeft(total, clock)
        self.left.times[0] = self.start
        self.done = 0
        self.failed = 0

    def step(self, outcome):
        self.done += 1
        self.failed += 0 if outcome.ok else 1
        if not self.enabled:
            return
        now = self.clock()
        self.left.record(self.done, now)
        elapsed = now - self.start
        left = self.left.seconds_left()
        bar = "#" * int(30 * self.done / self.total)
        status = "ok" if outcome.ok else "FAILED"
        msg = (f"{self.label} [{bar:<30}] {self.done}/{self.total}  {elapsed:6.1f} s, ~{left:5.1f} s left"
               f"  ({outcome.name}: {status})")
        tty = getattr(self.stream, "isatty", lambda: False)()
        self.stream.write(("\r" + msg + " " * 8) if tty else (msg + "\n"))
        if tty and self.done == self.total:
            self.stream.write("\n")
        self.stream.flush()


class Phases:
    """A line on stderr as each phase of a command's work after its progress bar begins (``paper``'s
    saturation runs, figures, report), with the time since the command began."""

    def __init__(self, label, stream=None, enabled=True, clock=time.perf_counter):
        self.label, self.enabled, self.clock = label, enabled, clock
        self.stream = stream or sys.stderr
        self.start = clock()

    def begin(self, text):
        if self.enabled:
            self.stream.write(f"{self.label}: {text} ({self.clock() - self.start:.1f} s so far)\n")
            self.stream.flush()


def default_jobs():
    return os.cpu_count() or 1


#: At most this many worker processes per core: more only add memory and switching (a warning says so).
MAX_JOBS_PER_CORE = 4
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def effective_jobs(jobs, tasks=None):
    """``jobs`` capped at ``MAX_JOBS_PER_CORE`` × the cores (with a ``DriveWarning``) and at the tasks."""
    import warnings

    from ..checks import DriveWarning
    cores = default_jobs()
    cap = MAX_JOBS_PER_CORE * cores
    if jobs > cap:
        warnings.warn(f"--jobs {jobs}: far above the {cores} cores of this machine; using {cap} processes "
                      f"(at most {MAX_JOBS_PER_CORE} per core)", DriveWarning, stacklevel=2)
        jobs = cap
    return max(1, min(jobs, tasks)) if tasks is not None else jobs


def _watch_parent(parent_pid, interval=0.5):
    """Portable fallback of PR_SET_PDEATHSIG: end this worker when its parent is gone."""
    import threading

    def watch():
        while True:
            time.sleep(interval)
            if os.getppid() != parent_pid:
                os._exit(1)
    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def worker_init(parent_pid):
    """Initializer of every worker process: it ends with its parent, even when the parent is SIGKILLed
    (on Linux the kernel sends SIGKILL through PR_SET_PDEATHSIG; elsewhere a watchdog thread polls)."""
    import signal
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)
    _watch_parent(parent_pid)
    # Ctrl-C reaches the whole process group: the parent decides (it saves what finished and ends the pool)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: set when :func:`end_pool` ended workers mid-task: the console script then leaves without the interpreter's
#: exit hooks (``models.cli.run``), where the pool's manager thread can wait forever on a worker ended mid-reply
WORKERS_ENDED = []


def end_pool(pool):
    """On Ctrl-C: drop the tasks not started and end the workers (they ignore SIGINT, ``worker_init``), so
    that leaving the pool does not wait for the running tasks."""
    pool.shutdown(wait=False, cancel_futures=True)
    for child in multiprocessing.active_children():
        child.terminate()
        WORKERS_ENDED.append(child.pid)


def run_parallel(function, tasks, jobs, finish, died):
    """Call ``function(*task)`` for every task in ``jobs`` processes (``jobs == 1``: in this process)
    and pass each result to ``finish`` in the parent as it arrives. ``function`` must be importable by
    name. If a worker process dies (killed, out of memory), every pending future fails with the pool,
    so the tasks not yet finished run again, each in a fresh process of its own: the one that kills its
    process is passed to ``finish(died(task))``, the others complete."""
    from concurrent.futures.process import BrokenProcessPool
    if jobs == 1:
        for task in tasks:
            finish(function(*task))
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    leftover = []
    jobs = effective_jobs(jobs, len(tasks))
    init = dict(mp_context=ctx, initializer=worker_init, initargs=(os.getpid(),))
    with ProcessPoolExecutor(max_workers=jobs, **init) as pool:
        futures = {pool.submit(function, *task): task for task in tasks}
        try:
            for fut in as_completed(futures):
                try:
                    result = fut.result()
                except BrokenProcessPool:
                    leftover.append(futures[fut])
                    continue
                finish(result)
        except KeyboardInterrupt:
            end_pool(pool)
            raise
    for task in leftover:  # isolated: one process per task
        with ProcessPoolExecutor(max_workers=1, **init) as pool:
            try:
                result = pool.submit(function, *task).result()
            except BrokenProcessPool:
                result = died(task)
        finish(result)


def run_variants(base, variants, solver, jobs=None, progress=True, label="study", on_result=None):
    """Run ``variants`` (list of ``(name, overrides)``) of ``base`` with ``solver`` in ``jobs`` processes.

    Returns the outcomes in the order of ``variants``. ``on_result(outcome)`` is called in the parent
    as each variant finishes (to save it at once, so that nothing computed is lost).
    """
    bar = StudyProgress(label, len(variants), enabled=progress)
    outcomes = {}

    def finish(out):
        outcomes[out.name] = out
        if on_result:
            on_result(out)
        bar.step(out)

    def died(task):
        name, _, overrides, _ = task
        return VariantOutcome(name, overrides, None, "the worker process died while running this variant")

    tasks = [((name, base, overrides, solver),) for name, overrides in variants]
    run_parallel(_run_one, tasks, jobs or default_jobs(), finish, lambda task: died(task[0]))
    return [outcomes[name] for name, _ in variants]
