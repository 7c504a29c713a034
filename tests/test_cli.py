"""The simulate command: files written, reloadable config, clear errors before any work."""
import csv
import json
from pathlib import Path

import numpy as np

import pytest

from models import COLUMNS, TimeSeries, load_config
from models.cli import main

ROOT = Path(__file__).resolve().parents[1]

BASE = Path(__file__).resolve().parents[1] / "runs" / "base.toml"


def test_simulate_writes_timeseries_config_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["simulate", str(BASE), "--set", "simulation.t_end=0.05", "--set", "drivetrain.c2=80",
                 "--solver", "reference", "--out", str(out), "--quiet"])
    assert code == 0
    ts = TimeSeries.read_csv(out / "timeseries.csv")
    assert len(ts) == 101 and ts.t[-1] == pytest.approx(0.05)
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert tuple(header.split(",")) == COLUMNS
    again = load_config(out / "config.toml")
    assert again.drivetrain.c2 == 80.0 and again.simulation.t_end == 0.05
    summary = json.loads((out / "summary.json").read_text())
    for key in ("P_el_kW", "E_el_kWs", "wall_time_s", "solver", "steps"):
        assert key in summary
    assert summary["steps"] == 500 and summary["solver"] == "reference"
    assert summary["P_el_kW"] == pytest.approx(summary["E_el_kWs"] / 0.05)
    assert "P_el" in capsys.readouterr().out


@pytest.mark.parametrize("argv, words", [
    (["--set", "drivetrain.k_2=1e7"], "did you mean drivetrain.k2"),
    (["--set", "simulation.h=2"], "simulation.h = 2"),
    (["--set", "k2"], "section.key=value"),
])
def test_bad_input_exits_2_with_message_before_work(tmp_path, capsys, argv, words):
    out = tmp_path / "run"
    assert main(["simulate", str(BASE), "--out", str(out), *argv]) == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_unknown_solver_is_refused(capsys):
    with pytest.raises(SystemExit) as info:
        main(["simulate", str(BASE), "--solver", "euler"])
    assert info.value.code == 2
    assert "euler" in capsys.readouterr().err


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["simulate", str(BASE), "--out", str(blocker / "sub")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_diverged_run_keeps_partial_results(tmp_path, capsys):
    out = tmp_path / "run"
    # Newton cannot pass the dry law's jump at zero creep in the direct-on-line transient (h = 5e-3, the
    # old case here, is now refused before the run: outside RK4's stability region,
    # tests/test_hardening_physics.py)
    code = main(["simulate", str(BASE), "--solver", "exudyn-implicit", "--set", "simulation.t_end=0.05",
                 "--out", str(out), "--quiet"])
    assert code == 1
    assert "run diverged" in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert len(TimeSeries.read_csv(out / "timeseries.csv")) > 1


@pytest.mark.parametrize("solver", ["exudyn-rk4", "exudyn-implicit"])
def test_simulate_with_exudyn_solvers_gives_the_reference_columns(tmp_path, solver):
    """Same files and the same time series as the reference, within the solver's own error."""
    runs = {}
    for s in ("reference", solver):
        out = tmp_path / s
        assert main(["simulate", str(BASE), "--set", "simulation.t_end=0.05", "--set", 'initial.currents="steady-state"',
                     "--set", 'track.adhesion="polach-dry"', "--solver", s, "--out", str(out), "--quiet"]) == 0
        runs[s] = TimeSeries.read_csv(out / "timeseries.csv")
        assert json.loads((out / "summary.json").read_text())["solver"] == s
    a, b = runs["reference"], runs[solver]
    tol = 1e-9 if solver == "exudyn-rk4" else 1e-2
    assert np.max(np.abs(a["omega_motor"] - b["omega_motor"])) < tol * 100


def test_the_console_script_exits_with_mains_code_and_complete_files(tmp_path):
    """models.cli.run, the console script: the exit code is main's, the printed lines reach the pipe, the
    files written are complete and the exit handlers run."""
    import subprocess
    import sys
    marker = tmp_path / "atexit_ran"
    code = ("import atexit, sys\n"
            f"atexit.register(lambda: open({str(marker)!r}, 'w').write('yes'))\n"
            "from models.cli import run\n"
            "sys.argv = ['wheelset-drive'] + sys.argv[1:]\n"
            "run()\n")
    out_dir = tmp_path / "s"
    ok = subprocess.run([sys.executable, "-c", code, "sweep", str(ROOT / "runs" / "base.toml"), "--param", "c2=10,20",
                         "--set", "simulation.t_end=0.01", "--out", str(out_dir), "--quiet"],
                        capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert "sweep: 2 variants" in ok.stdout and "written:" in ok.stdout  # both lines reach the pipe
    assert marker.read_text() == "yes"
    with open(out_dir / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    bad = subprocess.run([sys.executable, "-c", code, "sweep", str(ROOT / "runs" / "base.toml"), "--param", "c2=abc",
                          "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "drivetrain.c2 = 'abc'" in bad.stderr
