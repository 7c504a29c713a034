"""Issue 13, class 1: no result is lost or overwritten without being asked, no input file ever."""
import hashlib
import os
import json
import shutil
from pathlib import Path

import pytest

from models import load_config
from models.cli import main

BASE = Path(__file__).resolve().parents[1] / "runs" / "base.toml"
SHORT = ["--set", "simulation.t_end=0.02", "--quiet"]


def digest(folder):
    """SHA-256 of every file under ``folder``, by relative path: what "unchanged" means here."""
    folder = Path(folder)
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def earlier(tmp_path):
    """A folder with a complete earlier result."""
    out = tmp_path / "run"
    assert main(["simulate", str(BASE), "--out", str(out), *SHORT]) == 0
    return out


def test_simulate_into_an_earlier_result_is_refused_and_leaves_it(earlier, capsys):
    before = digest(earlier)
    assert main(["simulate", str(BASE), "--out", str(earlier), "--set", "drivetrain.c2=80", *SHORT]) == 2
    err = capsys.readouterr().err
    assert "not empty" in err and "--force" in err and str(earlier) in err
    assert digest(earlier) == before


def test_force_writes_over_an_earlier_result(earlier):
    assert main(["simulate", str(BASE), "--out", str(earlier), "--set", "drivetrain.c2=80", "--force", *SHORT]) == 0
    assert load_config(earlier / "config.toml").drivetrain.c2 == 80.0


def test_a_diverged_run_does_not_replace_a_complete_result(earlier, capsys):
    before = digest(earlier)
    # the implicit solver diverges at the dry law's jump within 15 ms
    code = main(["simulate", str(BASE), "--out", str(earlier), "--solver", "exudyn-implicit",
                 "--set", "simulation.t_end=0.05", "--quiet"])
    assert code == 2
    assert digest(earlier) == before
    assert json.loads((earlier / "summary.json").read_text())["status"] == "ok"


def test_out_holding_the_config_is_refused_even_with_force(tmp_path, capsys):
    folder = tmp_path / "user"
    folder.mkdir()
    config = folder / "config.toml"
    shutil.copy(BASE, config)
    before = config.read_bytes()
    for extra in ([], ["--force"]):
        assert main(["simulate", str(config), "--out", str(folder), *SHORT, *extra]) == 2
        err = capsys.readouterr().err
        assert "holds the input file" in err and "even with --force" in err
    assert config.read_bytes() == before
    assert sorted(p.name for p in folder.iterdir()) == ["config.toml"]


def test_out_as_a_symlink_to_the_config_folder_is_refused(tmp_path, capsys):
    folder = tmp_path / "user"
    folder.mkdir()
    config = folder / "config.toml"
    shutil.copy(BASE, config)
    link = tmp_path / "link"
    link.symlink_to(folder)
    assert main(["simulate", str(config), "--out", str(link), "--force", *SHORT]) == 2
    assert "holds the input file" in capsys.readouterr().err
    assert config.read_bytes() == BASE.read_bytes()


@pytest.mark.parametrize("argv", [
    ["stability", str(BASE)],
    ["paper", "--config", str(BASE)],
    ["calibrate", "--config", str(BASE)],
    ["sweep", str(BASE), "--param", "c2=50,60"],
])
def test_every_writing_command_refuses_a_non_empty_out(tmp_path, capsys, argv):
    out = tmp_path / "out"
    out.mkdir()
    (out / "earlier.txt").write_text("an earlier result")
    assert main([*argv, "--out", str(out)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["earlier.txt"]


def test_detect_never_writes_into_the_signals_folder(earlier, capsys):
    signals = earlier / "timeseries.csv"
    before = digest(earlier)
    assert main(["detect", str(signals), "--out", str(earlier), "--force"]) == 2
    assert "holds the input file" in capsys.readouterr().err
    assert digest(earlier) == before


def test_calibrate_write_never_replaces_the_config(tmp_path, capsys):
    config = tmp_path / "base.toml"
    shutil.copy(BASE, config)
    assert main(["calibrate", "--config", str(config), "--out", str(tmp_path / "cal"), "--write", str(config),
                 "--force"]) == 2
    assert "--write" in capsys.readouterr().err
    assert config.read_bytes() == BASE.read_bytes()


def test_a_different_sweep_does_not_replace_sweep_csv_but_the_same_one_resumes(tmp_path, capsys):
    out = tmp_path / "s"
    args = ["sweep", str(BASE), "--out", str(out), "--jobs", "1", *SHORT]
    assert main([*args, "--param", "c2=50,60"]) == 0
    table = (out / "sweep.csv").read_bytes()
    assert main([*args, "--param", "c2=50,70"]) == 2
    err = capsys.readouterr().err
    assert "different sweep" in err and "c2=50,60" in err and "c2=50,70" in err and "--force" in err
    assert (out / "sweep.csv").read_bytes() == table
    assert main([*args, "--param", "c2=50,60"]) == 0
    assert "0 run, 2 already complete" in capsys.readouterr().out
    assert main([*args, "--param", "c2=50,70", "--force"]) == 0
    assert [r.split(",")[1] for r in (out / "sweep.csv").read_text().splitlines()[1:]] == ["50.0", "70.0"]


def test_a_run_started_while_another_computes_takes_the_next_default_folder(tmp_path):
    """Two runs of one command without --out, the second started before the first wrote anything: the first
    holds its default folder by a claim, so the second numbers its own (both once wrote into out/base, the
    later over the earlier). A folder holding only a claim is still empty for its own run's checks."""
    from models.output import CLAIM, default_out, is_empty_folder, prepare_out
    base = tmp_path / "out" / "base"
    first = default_out(base)
    second = default_out(base)
    assert (first, second) == (base, tmp_path / "out" / "base-2")
    assert (first / CLAIM).exists() and is_empty_folder(first)
    prepare_out(first, force=False)  # the run's own check passes on its claimed folder


def test_a_claim_ends_with_its_process_and_an_unused_folder_goes_with_it(tmp_path):
    """A process that claimed a default folder and wrote nothing leaves no folder; one that wrote keeps its
    files and no claim."""
    import subprocess
    import sys
    code = ("import sys; from pathlib import Path; from models.output import default_out; "
            "out = default_out(Path(sys.argv[1])); "
            "(out / 'result.txt').write_text('x') if sys.argv[2] == 'write' else None")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    for mode in ("nothing", "write"):
        base = tmp_path / mode / "base"
        subprocess.run([sys.executable, "-c", code, str(base), mode], check=True, env=env)
        if mode == "nothing":
            assert not base.exists()
        else:
            assert sorted(p.name for p in base.iterdir()) == ["result.txt"]
