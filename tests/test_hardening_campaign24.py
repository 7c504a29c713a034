"""The bad inputs of issue 24's campaign that were silent, unclear or unbounded: each refused or warned
before the run, with the thing, its value and what is allowed."""
import os
import re
import warnings

import numpy as np
import pytest

from models import ConfigError, load_config
from models.analysis import detect as dt
from models.analysis.matrix import base_description
from models.analysis.paper import short_t_k_note
from models.checks import DriveWarning, check_run
from models.cli import main
from models.parameters import Track
from models.simulate import simulate
from models.vehicle import load_vehicle_config, parse_arrangement, vehicle_from_dict

RUNS = os.path.join(os.path.dirname(__file__), "..", "runs")


def _run(path):
    return os.path.join(RUNS, path)


@pytest.mark.parametrize("argv", [["stability", "CFG"], ["sweep", "CFG", "--param", "drivetrain.k2=1e7,2e7"],
                                  ["paper", "--matrix", "--config", "CFG"]])
def test_a_vehicle_config_given_to_a_drive_command_is_named_as_such(argv, tmp_path, capsys):
    argv = [a.replace("CFG", _run("locomotive_bobo.toml")) for a in argv] + ["--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "[locomotive] is a section of a vehicle config" in err and "did you mean" not in err
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_two_axle_tables_with_the_same_index_are_refused():
    data = {"locomotive": {"arrangement": "Bo'Bo'"},
            "axle": [{"index": 2, "track": {"adhesion": "wet"}}, {"index": 2, "track": {"adhesion": "dry"}}]}
    with pytest.raises(ConfigError, match=r"index = 2 is given twice \(also \[\[axle\]\] #1\)"):
        vehicle_from_dict(data)


@pytest.mark.parametrize("value", [[10000], [2] * 9, "Bo'" * 10000, [5]])
def test_an_arrangement_beyond_the_limits_is_refused_before_any_compile(value):
    with pytest.raises(ConfigError, match="allowed: 1..4 axles per bogie and 1..16 driven axles"):
        parse_arrangement(value)
    assert parse_arrangement([4, 4, 4, 4]) == (4, 4, 4, 4)  # the limits themselves are allowed


def test_a_megabyte_value_is_not_echoed_whole():
    big = "x" * 1_000_000
    for key in ("track.adhesion", "motor.Rs", "simulation.solver"):
        with pytest.raises(ConfigError) as info:
            load_config(_run("base.toml"), [f'{key}="{big}"'])
        text = str(info.value)
        assert len(text) < 600 and re.search(r"…\(100000\d characters\)", text) and key in text


def test_a_flag_that_is_not_a_bool_is_refused():
    p = load_config(_run("base.toml"), ["simulation.t_end=0.001"])
    with pytest.raises(TypeError, match=r"simulate\(allow_large='no'\): must be True or False \(not a str\)"):
        simulate(p, allow_large="no", progress=False)
    with pytest.raises(TypeError, match="check_size"):
        check_run(p, allow_large=1)


def test_strings_are_not_read_as_sequences():
    with pytest.raises(ConfigError, match="track.patches = 'wet': must be a list of tables"):
        Track(patches="wet")
    t = np.arange(4096) / 2000.0
    i_a, i_b = np.cos(377 * t), np.sin(377 * t)
    with pytest.raises(TypeError, match=r"detect\(band='20:400'\).*pair of numbers.*parse_band"):
        dt.detect(t, i_a, i_b, band="20:400")
    with pytest.raises(TypeError, match=r"detect\(channels='rotor_speed'\)"):
        dt.detect(t, i_a, i_b, channels="rotor_speed")
    assert dt.parse_band("20:400") == (20.0, 400.0)


@pytest.mark.parametrize("call", [lambda: dt.read_signals(None), lambda: load_vehicle_config(123)])
def test_a_path_of_the_wrong_type_is_named(call):
    with pytest.raises(TypeError, match="must be a str or pathlib.Path"):
        call()


def test_a_signal_file_above_the_limit_needs_allow_large(tmp_path, monkeypatch, capsys):
    path = tmp_path / "s.csv"
    t = np.arange(400) / 2000.0
    rows = "\n".join(f"{x:.6f},{np.cos(377 * x):.6f},{np.sin(377 * x):.6f}" for x in t)
    path.write_text("t,i_s_alpha,i_s_beta\n" + rows + "\n")
    monkeypatch.setattr(dt.signals, "MAX_SIGNAL_BYTES", path.stat().st_size - 1)
    with pytest.raises(ConfigError, match="above the limit of .* --allow-large"):
        dt.read_signals(path)
    assert dt.read_signals(path, allow_large=True)[0].size == 400
    assert main(["detect", str(path), "--out", str(tmp_path / "d")]) == 2
    assert "--allow-large" in capsys.readouterr().err


def test_a_signal_csv_missing_a_current_column_names_it(tmp_path, capsys):
    path = tmp_path / "a.csv"
    path.write_text("t,i_s_alpha\n0,1\n")
    assert main(["detect", str(path), "--out", str(tmp_path / "d")]) == 2
    assert "missing current column(s) i_s_beta" in capsys.readouterr().err


def test_a_dangling_symlink_as_out_is_named(tmp_path, capsys):
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere" / "zz")
    assert main(["simulate", _run("base.toml"), "--set", "simulation.t_end=0.01", "--out", str(link)]) == 2
    err = capsys.readouterr().err
    assert "is a symbolic link to" in err and "does not exist" in err and "Traceback" not in err


@pytest.mark.parametrize("value", ["1e300", "-0.2", "inf"])
def test_an_initial_twist_beyond_an_axle_s_yield_is_refused(value):
    with pytest.raises(ConfigError, match=r"initial.twist0 = .*within ±0.1 rad"):
        load_config(_run("base.toml"), [f"initial.twist0={value}"])


def test_control_settings_under_the_line_supply_are_warned_of():
    with pytest.warns(DriveWarning, match=r"control.T_demand.*supply.kind = \"line\".*ignored"):
        check_run(load_config(_run("base.toml"), ["control.T_demand=5000"]))
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriveWarning)
        check_run(load_config(_run("base.toml")))  # the defaults: no warning
        check_run(load_config(_run("foc.toml"), ["simulation.t_end=0.01"]))  # FOC uses them


def test_the_matrix_describes_its_base_column_from_the_config():
    assert base_description(load_config(_run("base.toml"))) == (
        "the base config as given (line supply, equal wheels, instantaneous creep law)")
    foc = base_description(load_config(_run("foc.toml")))
    assert "field-oriented control" in foc and "line supply" not in foc


def test_a_study_shorter_than_the_paper_s_t_k_says_so():
    assert short_t_k_note(load_config(_run("base.toml"))) is None
    note = short_t_k_note(load_config(_run("base.toml"), ["simulation.t_end=0.01"]))
    assert "0.01 s is shorter than the paper's 1 s" in note
