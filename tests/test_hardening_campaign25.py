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


def test_a_ctrl_c_swallowed_by_a_finalizer_is_raised_again(monkeypatch, tmp_path):
    """Python prints "Exception ignored in ..." for a KeyboardInterrupt raised in a finalizer and goes on:
    paper ran to its end after a Ctrl-C during its stability section. The hook raises the signal again."""
    import time

    import models.cli as cli

    class Finalized:
        def __del__(self):
            raise KeyboardInterrupt  # as a Ctrl-C arriving while a weakref callback runs

    def command(args):
        Finalized()  # dropped at once: its __del__ runs here and its exception is "ignored"
        time.sleep(0.5)  # the raised signal is handled here
        return 0

    monkeypatch.setattr(cli, "cmd_stability", command)
    assert main(["stability", _run("base.toml"), "--out", str(tmp_path / "o")]) == 130
    seen = []
    hook = cli.ctrl_c_in_a_finalizer(seen.append)
    other = types_info(ValueError("x"))
    hook(other)
    assert seen == [other]  # anything else goes to Python's own hook


def types_info(exc):
    import types
    return types.SimpleNamespace(exc_type=type(exc), exc_value=exc, exc_traceback=None, err_msg=None, object=None)


def test_an_os_error_the_checks_could_not_foresee_is_a_message(monkeypatch, tmp_path, capsys):
    import models.cli as cli

    def command(args):
        raise PermissionError(13, "Permission denied", "out/x/summary.json")

    monkeypatch.setattr(cli, "cmd_stability", command)
    assert main(["stability", _run("base.toml"), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert "cannot read or write 'out/x/summary.json': Permission denied" in err and "Traceback" not in err


def test_a_negative_range_after_an_option_reaches_the_command_s_check(tmp_path, capsys):
    # argparse took "-10:100:5" for an option ("expected one argument")
    assert main(["effort", _run("foc.toml"), "--speeds", "-10:100:5", "--out", str(tmp_path / "o")]) == 2
    assert "-10 km/h is negative" in capsys.readouterr().err
    from models.cli_input import join_dash_values
    assert join_dash_values(["--speeds", "-10:100:5", "--out", "-x"]) == ["--speeds=-10:100:5", "--out", "-x"]


def test_effort_beyond_any_railway_speed_is_refused_before_the_curve(tmp_path, capsys):
    # 5e8 km/h reached the motor's torque limit as a ValueError traceback (u_lim < 0)
    assert main(["effort", _run("foc.toml"), "--speeds", "0:1e9:3", "--out", str(tmp_path / "o")]) == 2
    assert "1e+09 km/h is faster than any railway vehicle; allowed: 0 to 720 km/h" in capsys.readouterr().err
    from models.effort import check_speeds
    with pytest.raises(ConfigError, match=r"speeds: 300 m/s \(1080 km/h\) is faster .* 0 <= v <= 200 m/s"):
        check_speeds([0.0, 300.0])
    assert check_speeds([0.0, 200.0]).tolist() == [0.0, 200.0]


def test_detect_window_is_checked_before_the_signals_are_read(tmp_path, capsys):
    path = tmp_path / "s.csv"
    path.write_text("not a csv at all\n")  # would be refused too, but only once read
    assert main(["detect", str(path), "--window", "-1", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--window -1: the analysis window must be a positive number of seconds" in err


def test_a_byte_not_utf8_deep_in_a_signal_file_is_named_with_its_line(tmp_path, capsys):
    from models.analysis.detect import read_signals
    rows = "".join(f"{k / 2000:.6f},{k % 7},{k % 5}\n" for k in range(3000))  # beyond the first read's buffer
    path = tmp_path / "s.csv"
    path.write_bytes(b"t,i_s_alpha,i_s_beta\n" + rows.encode() + b"1.5,\xff,0\n")
    with pytest.raises(ConfigError, match=r"s.csv, line 3002: byte b'\\xff' is not UTF-8 text"):
        read_signals(path)


def test_toml_errors_quote_their_line_and_a_key_outside_sections_names_its_section(tmp_path):
    from models import loads_config
    with pytest.raises(ConfigError, match=r"line 3 reads 'Rs = 0.4' \(a key or table given twice: give each once\)"):
        loads_config("[motor]\nRs = 0.3\nRs = 0.4\n")
    with pytest.raises(ConfigError, match=r"t_end = 2 stands outside any section; it belongs under \[simulation\]"):
        loads_config("t_end = 2\n")
    with pytest.raises(ConfigError, match=r"k22 = 1 stands outside any section and is no key of any; did you mean 'k2'"):
        loads_config("k22 = 1\n")


def test_vehicle_config_messages_name_the_file_and_the_nearest_section(tmp_path):
    from models.vehicle import load_vehicle_config
    loco = open(_run("locomotive_bobo.toml")).read()
    bad = tmp_path / "v.toml"
    bad.write_text(loco.replace("[locomotive]", "[locomotiv]"))
    with pytest.raises(ConfigError, match=r"it has \[locomotiv\]: did you mean \[locomotive\]\?"):
        load_vehicle_config(bad)
    with pytest.raises(ConfigError, match=r"base.toml' is a drive's config \(no \[locomotive\] section"):
        load_vehicle_config(_run("base.toml"))
    bad.write_bytes(b"[locomotive]\narrangement = \"\xe9\"\n")
    with pytest.raises(ConfigError, match=r"v.toml' is not UTF-8 \(byte b'\\xe9' at offset 28\)"):
        load_vehicle_config(bad)


def test_a_map_point_the_parameters_refuse_is_named_with_the_map(tmp_path, capsys):
    assert main(["stability", _run("base.toml"), "--map", "drivetrain.k2=-1e7:1e7:3", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--map 'drivetrain.k2=-1e7:1e7:3', the point -1e+07: drivetrain.k2 = -10000000.0: must be a finite" in err


def test_calibrate_write_a_folder_is_refused_and_a_new_folder_is_made(tmp_path, capsys, monkeypatch):
    (tmp_path / "d").mkdir()
    assert main(["calibrate", "--write", str(tmp_path / "d"), "--force", "--out", str(tmp_path / "o")]) == 2
    assert "is a folder: give the file to write the calibrated config to" in capsys.readouterr().err
    import types

    from models.analysis import calibrate as cal
    monkeypatch.setattr(cal, "calibrated_config", lambda base, best: types.SimpleNamespace(to_toml=lambda: "x = 1\n"))
    best = types.SimpleNamespace(residual=0.1, name="r=0.46", t_k=1.0)
    target = tmp_path / "new" / "deeper" / "c.toml"  # after a 94-s search this was a FileNotFoundError traceback
    cal.write_calibrated(None, best, [target])
    assert target.read_text().endswith("x = 1\n")


def test_check_run_refuses_an_unknown_solver():
    from models.checks import check_run
    with pytest.raises(ConfigError, match=r"check_run\(solver='bogus'\): unknown; allowed: reference, exudyn-rk4"):
        check_run(DriveParameters(), "bogus")


def test_linearize_names_the_value_that_is_no_drive():
    import exudyn as exu

    from models.exudyn_drive import linearize
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(ValueError, match=r"linearize\(drives='axle1'\): a str; allowed"):
        linearize(mbs, "axle1")


def test_a_local_dask_cluster_starts_its_workers_with_sigint_ignored():
    """A terminal's Ctrl-C reaches every process of the group: each Dask worker printed a KeyboardInterrupt
    traceback. Its workers inherit SIGINT ignored, as the pool's do; this process keeps its handler."""
    import signal

    from models.analysis.sweep_dask import _local_cluster
    seen = {}

    class Cluster:
        def __init__(self, **kwargs):
            seen["handler"] = signal.getsignal(signal.SIGINT)
            seen["kwargs"] = kwargs
            seen["logging"] = os.environ.get("DASK_LOGGING__DISTRIBUTED")

    before = signal.getsignal(signal.SIGINT)
    had = os.environ.get("DASK_LOGGING__DISTRIBUTED")
    _local_cluster(Cluster, 3)
    assert seen["handler"] is signal.SIG_IGN and seen["kwargs"]["n_workers"] == 3
    assert seen["logging"] == "critical"  # the workers' heartbeat tracebacks after a Ctrl-C
    assert signal.getsignal(signal.SIGINT) is before and os.environ.get("DASK_LOGGING__DISTRIBUTED") == had


def test_ctrl_c_of_calibrate_writes_the_points_so_far(monkeypatch, tmp_path, capsys):
    """calibrate kept nothing on Ctrl-C (its grid takes minutes): the points evaluated are written, ranked."""
    from models.analysis import calibrate as cal
    done = []

    def evaluate(task):
        if len(done) == 3:
            raise KeyboardInterrupt
        _, name, values = task
        done.append(cal.Candidate(name, values, residual=0.3 - 0.1 * len(done), phenomenon=True,
                                  energies=[1.0] * 8))
        return done[-1]

    monkeypatch.setattr(cal, "_evaluate", evaluate)
    total = len(list(cal.grid_points()))
    assert main(["calibrate", "--jobs", "1", "--quiet", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err
    assert f"calibrate interrupted after 3 of {total} grid points: they are written to" in err
    rows = (tmp_path / "o" / "calibration.csv").read_text().splitlines()
    assert len(rows) == 4  # the header and the three points, best (lowest residual) first
    assert [r.split(",")[7] for r in rows[1:]] == [repr(0.3 - 0.1 * k) for k in (2, 1, 0)]
    assert not (tmp_path / "o" / "calibrated.toml").exists()


def test_an_empty_out_is_refused_not_taken_for_the_default(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # "--out=" wrote into the default out/base
    assert main(["simulate", _run("base.toml"), "--set", "simulation.t_end=0.01", "--out="]) == 2
    assert "--out '': an empty folder name; give a folder, or leave --out out" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_vehicle_overrides_name_the_axle_list_and_a_negative_trailing_mass():
    from models.vehicle import load_vehicle_config
    with pytest.raises(ConfigError, match=r"--set 'axle.index=2': the \[\[axle\]\] tables are a list, not set by --set"):
        load_vehicle_config(_run("locomotive_bobo.toml"), ["axle.index=2"])  # was "[axle] is a section of a vehicle config"
    with pytest.raises(ConfigError, match=r"trailing.mass = -1: must be a number >= 0 \[kg\]"):
        load_vehicle_config(_run("locomotive_bobo.toml"), ["trailing.mass=-1"])  # was "without resistance data"


@pytest.mark.parametrize("arg, words", [
    ("t", r"signals: t = 't' \(a str\): must be a 1-D array of numbers"),  # was "could not convert string to float"
    (None, r"signals: t = None \(a NoneType\): must be a 1-D array"),  # was "i_alpha holds NaN ... at sample 0"
    ("2d", r"signals: t has shape \(64, 64\): must be a 1-D array")])
def test_detect_names_samples_that_are_no_1d_array(arg, words):
    import numpy as np

    from models.analysis.detect import detect
    t = np.arange(4096) / 2000.0
    with pytest.raises(ConfigError, match=words):
        detect(t.reshape(64, 64) if arg == "2d" else arg, np.cos(377 * t), np.sin(377 * t))


def test_two_map_axes_over_one_parameter_name_it(tmp_path, capsys):
    assert main(["stability", _run("base.toml"), "--map", "drivetrain.c2+drivetrain.c3=0:1000:3", "--map",
                 "drivetrain.c3=0:1:3", "--out", str(tmp_path / "o")]) == 2
    assert "the two axes vary the same parameter (drivetrain.c3): give each" in capsys.readouterr().err


@pytest.mark.parametrize("call, words", [
    ("add_drive(SYS(), p, sensors='no')", r"add_drive\(sensors='no'\): must be True or False"),  # read as true
    ("add_vehicle(SYS(), v, sensors='no')", r"add_vehicle\(sensors='no'\): must be True or False"),
    ("add_vehicle(SYS(), v, name=5)", r"add_vehicle\(name=5\): must be a non-empty str"),  # "int + str" TypeError
    ("add_vehicle(None, v)", r"add_vehicle\(mbs=None\): a NoneType; must be an exudyn MainSystem"),  # AttributeError
    ("add_user_prestep(None, lambda m, t: True)", r"add_user_prestep\(mbs=None\): a NoneType"),  # AttributeError
    ("linearize(None, [])", r"linearize\(mbs=None\): a NoneType"),
    ("linearize(SYS(), [], include_creep='no')", r"linearize\(include_creep='no'\): must be True or False"),
    ("simulate_vehicle(v, progress='x')", r"simulate_vehicle\(progress='x'\): must be True or False"),
    ("load_vehicle_config(VEHICLE, 'motor.Rs=1')", r"load_vehicle_config: overrides = 'motor.Rs=1' \(str\): must be a "
                                                   r"list"),  # was read letter by letter: "--set 'm'"
    ("load_vehicle_config(VEHICLE, [5])", r"load_vehicle_config: override 5 \(int\)")])
def test_the_api_refuses_flags_systems_and_overrides_of_the_wrong_type(call, words):
    import exudyn as exu

    from models.exudyn_drive import add_drive, add_user_prestep, linearize  # noqa: F401
    from models.vehicle import add_vehicle, load_vehicle_config, simulate_vehicle  # noqa: F401
    containers = []

    def SYS():
        containers.append(exu.SystemContainer())
        return containers[-1].AddSystem()

    names = dict(locals(), p=DriveParameters(), VEHICLE=_run("locomotive_bobo.toml"))
    names["v"] = load_vehicle_config(names["VEHICLE"])
    with pytest.raises(TypeError, match=words):
        eval(call, globals(), names)


def test_ctrl_c_of_a_stability_map_says_what_was_written(tmp_path, monkeypatch, capsys):
    """It said "nothing partial is kept" while operating_point.json and eigenvalues.csv were written."""
    from models.analysis import stability as st

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(st, "stability_map", interrupted)
    assert main(["stability", _run("base.toml"), "--map", "drivetrain.c2=0:100:3", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err
    assert "operating_point.json and eigenvalues.csv are written before a --map starts" in err
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["eigenvalues.csv", "operating_point.json"]


def test_axle_given_as_a_number_is_named_with_its_value():
    from models.vehicle import vehicle_from_dict
    with pytest.raises(ConfigError, match=r"axle = 5: the axle overrides must be an array of tables"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "axle": 5})


def test_ctrl_c_of_the_axle_load_map_says_what_its_files_hold(tmp_path, monkeypatch, capsys):
    """It said "nothing partial is kept" with axle_load.csv and .md written, when Ctrl-C came during the figure."""
    from models.analysis import axle_load

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(axle_load, "run_axle_load", interrupted)
    assert main(["paper", "--axle-load", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err
    assert "axle_load.csv and axle_load.md, where written, hold the whole map" in err and "nothing partial" not in err


@pytest.mark.parametrize("setting, value, allowed", [
    ("zero_pad", 0, "a whole number >= 1"), ("zero_pad", 2.5, "a whole number >= 1"),
    ("hop_fraction", 0, "a number in (0, 1]"), ("window_s", "0.25", "a number > 0 [s]"),
    ("window_s", 0.0, "a number > 0 [s]"), ("threshold_dB", float("nan"), "a finite number [dB]"),
    ("present_threshold", 1.5, "a number in [0, 1]"), ("min_floor", True, "a number > 0"),
    ("guard_Hz", -1.0, "a number >= 0 [Hz]")])
def test_detect_refuses_a_bad_setting_before_reading_the_record(setting, value, allowed):
    """Campaign cases A58-A61: zero_pad=0 was a ZeroDivisionError, hop_fraction=0 a hop of one sample, a str window
    Python's own message, a NaN threshold taken without a word. Refused naming the setting, before any work (the
    record here is not even valid: the check comes first)."""
    from models.analysis.detect import detect
    with pytest.raises(ConfigError) as err:
        detect([0.0], [0.0], [0.0], **{setting: value})
    assert f"detect({setting}=" in str(err.value) and allowed in str(err.value)


def test_detect_refuses_a_word_for_exclude_supply_harmonics():
    """Campaign case A69: 'no' was read as true."""
    from models.analysis.detect import detect
    with pytest.raises(ConfigError, match="exclude_supply_harmonics"):
        detect([0.0], [0.0], [0.0], exclude_supply_harmonics="no")
