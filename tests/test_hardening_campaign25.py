"""The cases of issue 24's campaign rerun as a whole (``benchmarks/campaign.py``) that were silent, unclear,
late or showed a traceback: each refused or warned before any long work, with the thing, its value and what
is allowed. Quick: no test here runs a simulation."""
import os

import pytest

from models import DriveParameters, load_config
from models.cli import main
from models.parameters import ConfigError

RUNS = os.path.join(os.path.dirname(__file__), "..", "runs")
RUNUP = os.path.join(RUNS, "traxx_runup_1000t.toml")


def _run(path):
    return os.path.join(RUNS, path)


@pytest.mark.parametrize("argv, words", [
    (["paper", "--s0", "0.1"], "--s0 0.1: only with --axle-load"),
    (["paper", "--k2", "1e7,2e7"], "--k2 1e+07,2e+07: only with --axle-load"),
    (["paper", "--matrix", "--axle-load"], "--matrix and --axle-load are two studies: give one")])
def test_paper_options_that_would_be_ignored_are_refused_before_the_study(argv, words, tmp_path, capsys):
    assert main(argv + ["--out", str(tmp_path / "o")]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_key_set_twice_is_warned_of_with_both_values(tmp_path, capsys):
    # the refusal of the unknown key comes after: nothing runs, the warning is said first
    argv = ["simulate", _run("base.toml"), "--set", "drivetrain.k2=1e7", "--set", "drivetrain.k2=2e7",
            "--set", "drivetrain.kk=1", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--set drivetrain.k2 given twice ('drivetrain.k2=1e7', then 'drivetrain.k2=2e7'): the last" in err
    assert main(argv[:2] + ["--set", "drivetrain.k2=1e7", "--set", "drivetrain.kk=1", "--out", str(tmp_path / "o")]) == 2
    assert "twice" not in capsys.readouterr().err  # once is no repeat


def test_solver_given_twice_is_warned_of(tmp_path, capsys):
    argv = ["simulate", _run("base.toml"), "--solver", "reference", "--set", "simulation.solver=exudyn-rk4",
            "--set", "drivetrain.kk=1", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "--solver reference and --set 'simulation.solver=exudyn-rk4' both name the solver" in capsys.readouterr().err


def test_runup_refuses_an_unknown_solver_by_its_choices(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["runup", RUNUP, "--solver", "rk45", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert "invalid choice: 'rk45'" in err and "exudyn-rk4" in err


def test_runup_above_the_speed_controller_s_target_is_refused_before_the_run(tmp_path, capsys):
    assert main(["runup", RUNUP, "--speed", "150", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--speed 150 km/h: above control.v_ref = 38.889 m/s (140 km/h)" in err and "<= 140" in err
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


class _Reached(Exception):
    """Raised by the stand-in simulate: the run would start."""


@pytest.fixture
def fake_runup(monkeypatch):
    """run_runup with a stand-in hand integration (190 s to the speed; the real one computes the steady effort
    curve, seconds of work) and a simulate that records its call: no simulation runs."""
    import importlib
    import types

    import numpy as np
    runup, sim = importlib.import_module("models.runup"), importlib.import_module("models.simulate")
    calls = {"simulate": 0, "written": []}
    monkeypatch.setattr(runup, "hand_runup", lambda vehicle, v: types.SimpleNamespace(t=np.array([0.0, 190.0])))

    def simulate(*args, **kwargs):
        calls["simulate"] += 1
        raise _Reached

    monkeypatch.setattr(sim, "simulate", simulate)
    monkeypatch.setattr(importlib.import_module("models.output"), "write_run",
                        lambda out, result: calls["written"].append((out, result)))
    return runup, sim, calls


def test_runup_shorter_than_the_hand_integration_is_refused_before_the_run(fake_runup, tmp_path, capsys):
    runup, _, calls = fake_runup
    assert main(["runup", RUNUP, "--set", "simulation.t_end=50", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "simulation.t_end = 50 s: the hand integration reaches 133 km/h only at t = 190 s" in err
    assert "a t_end above 190 s" in err and calls["simulate"] == 0
    with pytest.raises(_Reached):  # a t_end beyond the hand integration's time goes on to the run
        runup.run_runup(RUNUP, tmp_path / "p", overrides=["simulation.t_end=191"], progress=False)
    assert calls["simulate"] == 1


def test_runup_ctrl_c_writes_the_rows_so_far_and_says_it_does_not_resume(fake_runup, tmp_path, monkeypatch):
    from models.results import SimulationInterrupted
    runup, sim, calls = fake_runup
    partial = object()

    def interrupted(*args, **kwargs):
        raise SimulationInterrupted("interrupted at t = 3 s", partial)

    monkeypatch.setattr(sim, "simulate", interrupted)
    with pytest.raises(SimulationInterrupted, match=r"interrupted at t = 3 s: written to .*runup does not resume"):
        runup.run_runup(RUNUP, tmp_path / "o", progress=False)
    assert calls["written"] == [(tmp_path / "o", partial)]


@pytest.mark.parametrize("call, words", [
    (lambda mbs: __import__("models.exudyn_drive", fromlist=["add_drive"]).add_drive(mbs, _run("base.toml")),
     "add_drive(params='"),
    (lambda mbs: __import__("models.exudyn_drive", fromlist=["add_drive"]).add_drive(None, DriveParameters()),
     "add_drive(mbs=None): a NoneType; must be an exudyn MainSystem")])
def test_add_drive_names_a_wrong_system_or_parameters(call, words):
    import exudyn as exu
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(TypeError) as info:
        call(mbs)
    assert words in str(info.value) and isinstance(info.value, ConfigError)
