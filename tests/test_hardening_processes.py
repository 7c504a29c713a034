"""Issue 13, class 4: processes end with their parent; a resume reuses only what is complete; sweep.csv
is current after every finished variant and after Ctrl-C."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from models import DriveParameters
from models.analysis import sweep as sw

ROOT = Path(__file__).resolve().parents[1]
SHORT = DriveParameters().replace(simulation=dict(t_end=0.02))
SPECS = ["c2=50,60,70"]


def children(pid):
    """Live (not zombie) processes whose parent is ``pid``, from /proc."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(entry))
    return out


def alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_end_when_the_parent_is_sigkilled():
    script = textwrap.dedent(f"""
        import sys, time
        sys.path.insert(0, {str(ROOT)!r})
        from models.analysis.study import run_parallel
        run_parallel(time.sleep, [(60,), (60,)], 2, lambda r: None, lambda t: None)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script])
    workers = []
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and len(workers) < 2:
            time.sleep(0.05)
            workers = children(parent.pid)
        assert len(workers) == 2, "the pool did not start its two workers"
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 3
        while time.monotonic() < deadline and any(alive(w) for w in workers):
            time.sleep(0.05)
        assert not any(alive(w) for w in workers)
    finally:
        for pid in [parent.pid] + children(parent.pid) + workers:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


def test_a_resume_with_timeseries_added_writes_the_missing_ones(tmp_path):
    out = tmp_path / "s"
    sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, progress=False)
    assert not list(out.glob("variants/*/timeseries.csv"))
    _, counts = sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, keep_timeseries=True, progress=False)
    assert counts["run"] == 3
    files = list(out.glob("variants/*/timeseries.csv"))
    assert len(files) == 3 and all(sw.csv_rows(f) == 41 for f in files)  # 0.02 s / 5e-4 s + 1
    _, counts = sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, keep_timeseries=True, progress=False)
    assert counts["run"] == 0


def test_a_truncated_timeseries_is_not_reused_as_complete(tmp_path):
    out = tmp_path / "s"
    sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, keep_timeseries=True, progress=False)
    victim = sorted(out.glob("variants/*/timeseries.csv"))[0]
    whole = victim.read_bytes()
    victim.write_bytes(whole[: len(whole) // 2])  # cut mid-line, as a killed writer leaves it
    _, counts = sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, keep_timeseries=True, progress=False)
    assert counts["run"] == 1 and counts["skipped"] == 2
    assert victim.read_bytes() == whole


def test_sweep_csv_is_current_after_every_finished_variant_and_after_ctrl_c(tmp_path, monkeypatch):
    out = tmp_path / "s"
    seen = []
    real = sw._worker

    def worker(key, params, solver, keep):
        # what sweep.csv says when the next variant starts: every earlier one finished
        table = sw.sweep_summary(out)
        seen.append(sum(r["status"] == "ok" for r in table))
        if len(seen) == 3:
            raise KeyboardInterrupt
        return real(key, params, solver, keep)

    monkeypatch.setattr(sw, "_worker", worker)
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(SHORT, SPECS, out, "reference", jobs=1, progress=False, batch=False)
    assert seen == [0, 1, 2]
    assert [r["status"] for r in sw.sweep_summary(out)] == ["ok", "ok", "pending"]


#: The command line as a terminal starts it: SIGINT's default action first. A shell starting the tests as a
#: background job hands its children SIGINT ignored, and a Python started so (like one under ``nohup``) keeps
#: ignoring it, as it should: the package's Ctrl-C handling then never runs (the run finished, exit 0). Set in
#: the child itself, not by ``preexec_fn`` (not safe in a parent with threads).
TERMINAL_CLI = ("import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
                "runpy.run_module('models.cli', run_name='__main__', alter_sys=True)")


def _ctrl_c(tmp_path, args, marker):
    """Run the CLI ``args`` in its own process group, wait for ``marker`` on stderr (hang guard: 120 s), send
    SIGINT to the whole group as a terminal's Ctrl-C does, and return (rc, stderr, the output folder, the
    process's children alive at the signal). The child starts with SIGINT's default action (``TERMINAL_CLI``)."""
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", TERMINAL_CLI, *args, "--out", str(out)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    err, kids = "", []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = proc.stderr.readline()
            err += line
            if not line or marker in line:
                break
        assert marker in err, f"never saw {marker!r}: {err[-2000:]}"
        kids = children(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)
        err += proc.communicate(timeout=60)[1]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, err, out, kids


@pytest.mark.parametrize("solver", ["reference", "exudyn-rk4"])
def test_ctrl_c_of_simulate_keeps_the_rows_so_far(tmp_path, solver):
    import json
    # long enough that the progress bar (shown after 2 s) appears on a fast machine too: 1000 s simulated
    rc, err, out, _ = _ctrl_c(tmp_path, ["simulate", "runs/base.toml", "--solver", solver, "--no-plot", "--allow-large",
                                         "--set", "simulation.t_end=1000", "--set", "simulation.output_dt=0.002"],
                              f"{solver} [")
    assert rc == 130, err
    assert "Traceback" not in err and "does not resume" in err, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and 0 < summary["t_end_s"] < 1000
    rows = (out / "timeseries.csv").read_text().splitlines()
    t_last = float(rows[-1].split(",")[0])
    assert t_last == pytest.approx(summary["t_end_s"]) and f"t = {t_last:.6g} s" in err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_of_paper_keeps_the_finished_variants_and_ends_its_workers(tmp_path):
    rc, err, out, kids = _ctrl_c(tmp_path, ["paper", "--jobs", "2", "--solver", "reference"], "paper [")
    assert rc == 130, err
    assert "Traceback" not in err and "paper does not resume" in err and "resumes" not in err, err
    done = [d for d in (out / "variants").iterdir() if (d / "summary.json").exists()]
    assert done, "no finished variant kept"
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(alive(k) for k in kids):
        time.sleep(0.05)
    assert not any(alive(k) for k in kids)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_of_a_sweep_says_it_resumes_and_keeps_what_finished(tmp_path):
    args = ["sweep", "runs/base.toml", "--jobs", "2", "--solver", "exudyn-rk4", "--set", "simulation.t_end=2",
            "--param", "c2=40,45,50,55,60,65,70,75,80"]
    rc, err, out, kids = _ctrl_c(tmp_path, args, "sweep [")
    assert rc == 130, err
    assert "Traceback" not in err and "resume" in err, err
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(alive(k) for k in kids):
        time.sleep(0.05)
    assert not any(alive(k) for k in kids)
    done = sum(r["status"] == "ok" for r in sw.sweep_summary(out))
    assert 1 <= done < 9
