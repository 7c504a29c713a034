"""The campaign's process faults (``benchmarks/campaign.py``): Ctrl-C of every long command, a Dask worker
killed mid-sweep, the Dask client and a process-pool sweep interrupted and resumed, each resumed sweep
compared bit for bit (every column but the wall time) with the same sweep on ``--jobs 2``."""
from __future__ import annotations

import csv
import os
import signal
import time
from pathlib import Path

#: A sweep of 12 variants, each some seconds on exudyn-rk4, so that a fault lands mid-sweep.
SWEEP = ["sweep", "{runs}/base.toml", "--solver", "exudyn-rk4", "--set", "simulation.t_end=0.4",
         "--param", "drivetrain.c2+drivetrain.c3=50:160:12"]


def default_sigint():
    """In the child before it starts: SIGINT back to its default, so that Python installs its Ctrl-C handler
    (a campaign started in the background of a shell inherits SIGINT ignored, and so would every command)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _fill(argv, folder, runs):
    return [a.replace("{runs}", str(runs)).replace("{d}", str(folder)) for a in argv]


def rows(path):
    with open(path, newline="") as fh:
        out = list(csv.DictReader(fh))
    for r in out:
        r.pop("wall_time_s", None)
    return out


def done(path):
    try:
        return sum(r["status"] == "ok" for r in rows(path))
    except (OSError, KeyError):
        return 0


def group_pids(pgid):
    """Live processes of process group ``pgid`` (from /proc), with their command lines."""
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            cmd = Path(f"/proc/{entry}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if int(stat[2]) == pgid and stat[0] != "Z":
            found[int(entry)] = cmd
    return found


def _background(cmd, folder, env_root):
    import subprocess
    import sys
    env = dict(os.environ, PYTHONPATH=str(env_root), PYTHONUNBUFFERED="1")
    fe = open(folder / ".stderr", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "models.cli", *cmd], cwd=folder, env=env,
                            stdout=subprocess.DEVNULL, stderr=fe, stdin=subprocess.DEVNULL, start_new_session=True,
                            preexec_fn=default_sigint)
    return proc, fe


def _wait(proc, seconds):
    try:
        proc.wait(timeout=seconds)
        return True
    except Exception:
        return False


def _end(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except OSError:
        pass
    proc.wait()


def _compare(folder, name):
    a, b = rows(folder / "ref" / "sweep.csv"), rows(folder / name / "sweep.csv")
    if len(b) != len(a) or any(r["status"] != "ok" for r in b):
        return "lost", f"{sum(r['status'] == 'ok' for r in b)} of {len(a)} variants ok after the resume"
    if a != b:
        diff = next(k for k, (x, y) in enumerate(zip(a, b)) if x != y)
        return "silently wrong", f"row {diff} differs from --jobs 2: {a[diff]} vs {b[diff]}"
    return None


def faulted_sweep(case, folder, launch, how):
    """``how``: "kill-worker" (SIGKILL one Dask worker after the first finished variant), "ctrl-c-dask" or
    "ctrl-c-pool" (SIGINT to the command's group after the first finished variant, then the same command
    again to resume). The reference is the same sweep on ``--jobs 2``."""
    runs, root = Path(__file__).resolve().parents[1] / "runs", Path(__file__).resolve().parents[1]
    rc, _, err, _, timed = launch(_fill(SWEEP, folder, runs) + ["--out", "ref", "--jobs", "2", "--quiet"],
                                  timeout=900)[:5]
    if rc != 0 or timed:
        return "unclear", f"the --jobs 2 reference sweep failed: exit {rc}: {err.strip()[-200:]}"
    extra = ["--jobs", "2"] if how == "ctrl-c-pool" else ["--dask-local", "2"]
    cmd = _fill(SWEEP, folder, runs) + ["--out", "f", *extra]
    proc, fe = _background(cmd, folder, root)
    try:
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and proc.poll() is None and done(folder / "f" / "sweep.csv") < 1:
            time.sleep(0.2)
        if proc.poll() is not None:
            return "unclear", f"the sweep ended (exit {proc.returncode}) before the fault could be made"
        if how == "kill-worker":
            workers = [p for p, c in group_pids(proc.pid).items() if "spawn_main" in c or "forkserver" in c]
            workers = [p for p in workers if p != proc.pid]
            if not workers:
                return "unclear", f"no Dask worker process found in {group_pids(proc.pid)}"
            os.kill(workers[-1], signal.SIGKILL)
            if not _wait(proc, 900):
                return "hang", "the sweep did not finish within 900 s after a worker was killed"
            if proc.returncode != 0:
                return "lost", f"exit {proc.returncode} after a worker was killed: {_tail(folder)}"
            return _compare(folder, "f") or ("clear", f"a worker killed: every variant ok and equal to --jobs 2; "
                                                      f"{_tail(folder)}")
        os.killpg(proc.pid, signal.SIGINT)
        if not _wait(proc, 120):
            return "hang", "still running 120 s after Ctrl-C"
        time.sleep(2.0)
        left = {p: c for p, c in group_pids(proc.pid).items()}
        text = (folder / ".stderr").read_text(errors="replace")
        if left:
            return "orphans", f"{len(left)} processes of the sweep alive 2 s after it left: {list(left.values())[:2]}"
        if "Traceback (most recent call last)" in text:
            return "traceback", text.strip().splitlines()[-1]
        if proc.returncode != 130 or "resume" not in text:
            return "unclear", f"exit {proc.returncode} after Ctrl-C: {_tail(folder)}"
        kept = done(folder / "f" / "sweep.csv")
        rc2, out2, err2, _, timed2 = launch(cmd + ["--quiet"], timeout=900)[:5]
        if timed2:
            return "hang", "the resume did not finish within 900 s"
        if rc2 != 0:
            return "lost", f"the resume failed: exit {rc2}: {err2.strip()[-200:]}"
        return _compare(folder, "f") or ("clear", f"Ctrl-C kept {kept} variants, exit 130, no process left; the "
                                                  f"resume: {out2.strip().splitlines()[0][:120]}; equal to --jobs 2")
    finally:
        if proc.poll() is None:
            _end(proc)
        fe.close()


def _tail(folder):
    lines = [ln for ln in (folder / ".stderr").read_text(errors="replace").splitlines() if ln.strip()]
    return lines[-1][:160] if lines else ""


def add_faults(cli, Case, CASES):
    try:
        import distributed  # noqa: F401
        dask = True
    except ImportError:
        dask = False
    G = "faults"
    for how in ("kill-worker", "ctrl-c-dask", "ctrl-c-pool"):
        if how != "ctrl-c-pool" and not dask:
            continue
        CASES.append(Case(id=f"K-{how}", group=G, argv=tuple(SWEEP + (["--jobs", "2"] if how == "ctrl-c-pool" else
                                                                     ["--dask-local", "2"])),
                          runner=lambda case, folder, launch, how=how: faulted_sweep(case, folder, launch, how),
                          note=how))
    ctrl_c = [
        ("C01-ctrl-c-stability-map", ["stability", "{runs}/base.toml", "--map", "drivetrain.c2=0:1000:200", "--map",
                                      "drivetrain.k2=1e7:1e8:200", "--allow-large", "--out", "o"], "", 6.0,
         ("interrupted",)),
        ("C02-ctrl-c-calibrate", ["calibrate", "--jobs", "2", "--out", "o"], "calibrate [", 3.0,
         ("interrupted after", "calibration.csv")),
        ("C03-ctrl-c-vehicle-ref", ["simulate", "{runs}/locomotive_bobo.toml", "--solver", "reference", "--out", "o",
                                    "--set", "simulation.t_end=200", "--allow-large"], "", 25.0, ("interrupted",)),
        ("C04-ctrl-c-vehicle-rk4", ["simulate", "{runs}/locomotive_bobo.toml", "--out", "o", "--no-plot",
                                    "--set", "simulation.t_end=200", "--allow-large"], "exudyn-rk4 [", 3.0,
         ("interrupted",)),
        ("C05-ctrl-c-runup", ["runup", "{runs}/traxx_runup_1000t.toml", "--out", "o"], "", 25.0, ("interrupted",)),
        ("C06-ctrl-c-paper-matrix", ["paper", "--matrix", "--jobs", "2", "--solver", "reference", "--out", "o"],
         "", 30.0, ("does not resume",)),
        ("C07-ctrl-c-sweep-pool", ["sweep", "{runs}/base.toml", "--param", "drivetrain.c2=50:500:200", "--jobs", "2",
                                   "--solver", "exudyn-rk4", "--set", "simulation.t_end=0.5", "--out", "o"],
         "sweep [", 2.0, ("resume",)),
        ("C08-ctrl-c-effort", ["effort", "{runs}/foc.toml", "--speeds", "0:200:20000", "--out", "o"], "", 6.0,
         ("interrupted",)),
        ("C10-ctrl-c-paper-figures", ["paper", "--jobs", "2", "--solver", "reference", "--out", "o"],
         "paper: figure 4 of 7", 0.3, ("paper does not resume",)),
        ("C11-ctrl-c-paper-report", ["paper", "--jobs", "2", "--solver", "reference", "--out", "o"],
         "paper: the report", 0.1, ("paper does not resume",)),
        ("C09-ctrl-c-axle-load", ["paper", "--axle-load", "--out", "o"], "", 1.5, ("interrupted",)),
    ]
    for id, argv, marker, delay, words in ctrl_c:
        CASES.append(Case(id=id, group=G, argv=tuple(argv), sigint_on=marker, sigint_delay=delay, expect_rc=130,
                          words=words, timeout=600))
    CASES.append(Case(id="C13-ctrl-c-runup-reference", group=G, argv=("runup", "{runs}/traxx_runup_1000t.toml", "--out",
                                                                     "o"), sigint_on="hand integration done",
                      sigint_delay=10.0, expect_rc=130, words=("nothing partial is kept",), timeout=600,
                      note="a vehicle on the reference solver is one kernel call: nothing partial to keep"))
    CASES.append(Case(id="C12-ctrl-c-runup-run", group=G, argv=("runup", "{runs}/traxx_runup_1000t.toml", "--solver",
                                                               "exudyn-rk4", "--out", "o"),
                      sigint_on="hand integration done", sigint_delay=10.0, expect_rc=130,
                      words=("runup does not resume",), kept=("o/timeseries.csv", "o/summary.json"), timeout=600))
