"""The timings the documentation quotes, measured in one run, with the machine and the date.

    python benchmarks/performance.py [--repeat 3] [--with-tests] [--write]

Runs the commands a user runs, each as its own process in a scratch folder, as a user sees them (start-up,
numba's cache, the files and figures included): `wheelset-drive paper` on an empty numba cache, then again;
`simulate runs/base.toml` with the reference and the Exudyn RK4 solver; the README's 41 × 61 stability map;
the README's 16-variant sweep; `--help`; with `--with-tests` the quick test subset `pytest -m "not slow"`.
Prints a markdown section; `--write` puts it into docs/performance.md between its markers, the one place the
README and docs/ take their timings from. The machine is shared, so each figure is the median of `--repeat`
rounds (the first-run figure and the test subset: one round), and the load average before and after is given.
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "performance.md"
BEGIN = "<!-- benchmarks/performance.py: begin -->"
END = "<!-- benchmarks/performance.py: end -->"
MAP = ["--map", "c2+c3=0:1000:41", "--map", "s0=0.005:0.5:61"]
SWEEP = ["--param", "k2+k3=1e7,2e7,3.5e7,6.9e7", "--param", "c2+c3=50:200:4", "--jobs", "2"]


CPU_SECONDS = []  # the CPU time (user + system, the process and its children) of each run, in order


def _children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(argv, cwd, env, pattern=None):
    """Wall time of ``argv`` as a process [s], and the float ``pattern``'s group reads from its output. Its CPU
    time is appended to ``CPU_SECONDS``: on a loaded machine the wall time grows with the load, the CPU
    time much less."""
    t0, c0 = time.perf_counter(), _children_cpu()
    proc = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    CPU_SECONDS.append(_children_cpu() - c0)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    found = re.search(pattern, proc.stdout, re.M) if pattern else None
    return wall, (float(found.group(1)) if found else None)


def median_of(rounds, argv, cwd, env, pattern=None):
    walls, inner = [], []
    del CPU_SECONDS[:]
    for _ in range(rounds):
        w, x = run(argv, cwd, env, pattern)
        walls.append(w)
        if x is not None:
            inner.append(x)
    return statistics.median(walls), (statistics.median(inner) if inner else None), walls


def _cpu() -> tuple:
    """The median CPU time of the rounds just run [s], as a one-element tuple (the rows' first field)."""
    return (f"{statistics.median(CPU_SECONDS):.1f} s",)


def machine() -> list:
    cpu = "unknown CPU"
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    versions = []
    for mod in ("numpy", "numba", "exudyn"):
        try:
            versions.append(f"{mod} {__import__(mod).__version__}")
        except Exception:  # reported as missing, the figures are still taken
            versions.append(f"{mod} ?")
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "?"
    return [f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}",
            f"Python {platform.python_version()}, " + ", ".join(versions), f"commit {commit}"]


def measure(repeat, with_tests) -> list:
    py = sys.executable
    cli = [py, "-m", "models.cli"]
    load0 = os.getloadavg()
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
        cold = {**env, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cache")}
        (Path(tmp) / "runs").symlink_to(ROOT / "runs")
        del CPU_SECONDS[:]
        w, _ = run(cli + ["paper", "--quiet", "--out", "out/cold"], tmp, cold)
        rows.append(_cpu() + ("`wheelset-drive paper`, first run (empty numba cache: it compiles)", f"{w:.1f} s",
                     "`wheelset-drive paper`", 1))
        w, _, _ = median_of(repeat, cli + ["paper", "--quiet", "--force", "--out", "out/warm"], tmp, cold)
        rows.append(_cpu() + ("`wheelset-drive paper`, again (numba's cache)", f"{w:.1f} s", "`wheelset-drive paper`", repeat))
        for solver in ("reference", "exudyn-rk4"):
            w, inner, _ = median_of(repeat, cli + ["simulate", "runs/base.toml", "--solver", solver, "--quiet",
                                                   "--force", "--out", f"out/{solver}"], tmp, cold,
                                    r" in ([0-9.]+) s wall")
            rows.append(_cpu() + (f"`simulate runs/base.toml` (1 s simulated), {solver}: the run / the whole command",
                         f"{inner:.3f} s / {w:.2f} s", f"`wheelset-drive simulate runs/base.toml --solver {solver}`",
                         repeat))
        w, inner, _ = median_of(repeat, cli + ["stability", "runs/base.toml", *MAP, "--force", "--out", "out/map"],
                                tmp, cold, r"stability map: \d+ points in ([0-9.]+) s")
        rows.append(_cpu() + ("a 41 × 61 stability map: the map / per point / the whole command",
                     f"{inner:.2f} s / {1e3 * inner / (41 * 61):.2f} ms / {w:.2f} s",
                     "`wheelset-drive stability runs/base.toml " + " ".join(MAP) + "`", repeat))
        w, _, _ = median_of(repeat, cli + ["sweep", "runs/base.toml", *SWEEP, "--quiet", "--force", "--out",
                                           "out/sweep"], tmp, cold)
        rows.append(_cpu() + ("a 16-variant sweep (1 s each), `--jobs 2`, the whole command (run anew: `--force`)",
                     f"{w:.2f} s", "`wheelset-drive sweep runs/base.toml " + " ".join(SWEEP) + "`", repeat))
        w, _, _ = median_of(repeat, cli + ["--help"], tmp, cold)
        rows.append(_cpu() + ("`wheelset-drive --help` (start-up)", f"{w:.2f} s", "`wheelset-drive --help`", repeat))
    if with_tests:
        del CPU_SECONDS[:]
        w, _ = run([py, "-m", "pytest", "-q", "-p", "no:randomly", "-m", "not slow"], ROOT, env)
        rows.append(_cpu() + ("the quick test subset", f"{w:.0f} s", '`python -m pytest -q -m "not slow"`', 1))
    load1 = os.getloadavg()
    lines = [BEGIN, "", f"Measured {date} by `python benchmarks/performance.py --repeat {repeat}"
             + (" --with-tests" if with_tests else "") + "` on:", ""]
    lines += [f"- {m}" for m in machine()]
    lines += [f"- load average (1 min) {load0[0]:.1f} before, {load1[0]:.1f} after (a shared machine: other "
              f"work ran alongside: the wall times grow with the load; the CPU time, user + system of the command and its "
              f"processes, much less, and is what a quiet machine's wall time is close to for a one-process command)",
              "", "| what | wall time | CPU time | command | rounds (median) |", "|---|---|---|---|---|"]
    lines += [f"| {what} | {t} | {cpu} | {cmd} | {n} |" for cpu, what, t, cmd, n in rows]
    return lines + ["", END]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="rounds per figure (median)")
    ap.add_argument("--with-tests", action="store_true", help='also time the quick test subset (pytest -m "not slow")')
    ap.add_argument("--write", action="store_true", help="write the section into docs/performance.md")
    args = ap.parse_args(argv)
    section = "\n".join(measure(args.repeat, args.with_tests))
    print(section)
    if args.write:
        text = DOC.read_text(encoding="utf-8")
        head, rest = text.split(BEGIN, 1)
        DOC.write_text(head + section + rest.split(END, 1)[1], encoding="utf-8")
        print(f"written: {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
