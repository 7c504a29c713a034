"""The example scripts in ``runs/`` write where the commands write (issue 24, item 1): without ``--out`` into
their own ``out/<name>``, numbered -2, -3, ... where it holds a result; an explicit ``--out`` that holds anything
refused, with the commands' words, unless ``--force``; the folder said first. All checked before any work: each
script's ``main`` runs in-process with every function it imports from the package and from Exudyn replaced by
one that fails the test, and the run stops where the folder is decided, so no simulation runs here."""
from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Each script that writes files and its default folder, written out here (not read from the scripts).
DEFAULTS = {
    "backlash_variants": "out/backlash",
    "example_bobo_rods": "out/example_bobo_rods",
    "example_bogie": "out/example_bogie",
    "example_locomotive": "out/example_locomotive",
    "example_rigid_body": "out/example_rigid_body",
    "example_vehicle_mass": "out/example_vehicle_mass",
    "foc_active_damping": "out/foc_active_damping",
    "foc_wet_patch": "out/foc_wet_patch",
    "readhesion_compare": "out/readhesion",
    "saturation_variants": "out/saturation",
    "standstill_lag": "out/standstill_lag",
}
#: What a script may call before its folder is decided: reading and checking its configs.
ALLOWED_BEFORE = {"load_config", "loads_config", "load_vehicle_config", "add_out_options", "script_out"}
#: Signs in a script's source that it writes files.
WRITES = re.compile(r"savefig\(|write_csv\(|write_run\(|write_text\(|open\([^)]*[\"']w")


class WorkStarted(AssertionError):
    """A script called into the package or Exudyn before its output folder was checked."""


class FolderDecided(Exception):
    """Raised by the wrapped ``script_out`` once the real one returned: the run stops there."""


def _guard(name):
    def refuse(*args, **kwargs):
        raise WorkStarted(f"{name} called before the output folder was checked")
    return refuse


class _GuardModule(types.ModuleType):
    def __repr__(self):
        return f"<guard of module {self.__name__!r}>"

    def __getattr__(self, attr):
        raise WorkStarted(f"{self.__name__}.{attr} used before the output folder was checked")


def load_guarded(name, monkeypatch, decided):
    """``runs/<name>.py`` as a fresh module whose package and Exudyn functions fail the test if called, and
    whose ``script_out`` records the folder the real one decides and stops the run there."""
    spec = importlib.util.spec_from_file_location(f"_guarded_{name}", ROOT / "runs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for key, obj in list(vars(module).items()):
        source = obj.__name__ if isinstance(obj, types.ModuleType) else getattr(obj, "__module__", None) or ""
        if not source.startswith(("models", "electric", "exudyn")) or key in ALLOWED_BEFORE:
            continue
        if isinstance(obj, types.ModuleType):
            monkeypatch.setattr(module, key, _GuardModule(obj.__name__))
        elif callable(obj):
            monkeypatch.setattr(module, key, _guard(f"{name}: {key}"))
    real = module.script_out

    def wrapped(parser, args, inputs=()):
        decided.append(real(parser, args, inputs))
        raise FolderDecided
    monkeypatch.setattr(module, "script_out", wrapped)
    return module


def test_every_script_that_writes_files_takes_out_and_force():
    """Every ``runs/*.py`` that writes files uses the shared options and is listed above; its usage line
    shows them."""
    writing = sorted(p.stem for p in (ROOT / "runs").glob("*.py") if WRITES.search(p.read_text(encoding="utf-8")))
    assert writing == sorted(DEFAULTS)
    for name in writing:
        text = (ROOT / "runs" / f"{name}.py").read_text(encoding="utf-8")
        assert "add_out_options(" in text and "script_out(" in text, name
        usage = next(line for line in text.splitlines() if line.strip().startswith(f"python runs/{name}.py"))
        assert "[--out DIR] [--force]" in usage, usage


@pytest.mark.parametrize("name", sorted(DEFAULTS))
def test_a_scripts_default_folder_is_numbered_where_it_holds_a_result(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    base = Path(DEFAULTS[name])
    base.mkdir(parents=True)
    (base / "earlier.csv").write_text("an earlier result\n")
    decided = []
    module = load_guarded(name, monkeypatch, decided)
    with pytest.raises(FolderDecided):
        module.main([])
    assert decided == [Path(f"{base}-2")]
    assert Path(f"{base}-2").is_dir()  # made at once (empty: a second run started now would take it too)
    assert sorted(p.name for p in base.iterdir()) == ["earlier.csv"]
    first = capsys.readouterr().out.splitlines()[0]
    assert first == f"output folder: {base}-2, as {base} holds an earlier result (--out DIR to choose)"
    with pytest.raises(FolderDecided):  # --force without --out: the default itself, as the commands do
        module.main(["--force"])
    assert decided[-1] == base


def _cli_refusal(folder, capsys):
    """The message the ``simulate`` command gives for ``--out folder``, from the command itself."""
    from models.cli import main
    assert main(["simulate", str(ROOT / "runs" / "base.toml"), "--out", str(folder)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wheelset-drive: error: "), err
    return err.removeprefix("wheelset-drive: error: ")


@pytest.mark.parametrize("name", sorted(DEFAULTS))
def test_a_non_empty_explicit_out_is_refused_before_any_work_unless_forced(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    held = tmp_path / "held"
    held.mkdir()
    (held / "earlier.csv").write_text("an earlier result\n")
    message = _cli_refusal(held, capsys)
    assert "exists and is not empty" in message and "--force" in message
    decided = []
    module = load_guarded(name, monkeypatch, decided)
    with pytest.raises(SystemExit) as exc:
        module.main(["--out", str(held)])
    assert exc.value.code == 2 and decided == []
    said = capsys.readouterr()
    assert message in said.err and said.out == ""
    assert sorted(p.name for p in held.iterdir()) == ["earlier.csv"] and not (tmp_path / "out").exists()
    with pytest.raises(FolderDecided):
        module.main(["--out", str(held), "--force"])
    assert decided == [held]
    assert capsys.readouterr().out.splitlines()[0] == f"output folder: {held}"


def test_a_refusal_in_a_real_process_exits_2_with_the_message_and_nothing_else(tmp_path):
    """One script as a user runs it: exit status 2, the refusal on stderr, nothing on stdout."""
    held = tmp_path / "held"
    held.mkdir()
    (held / "earlier.csv").write_text("an earlier result\n")
    proc = subprocess.run([sys.executable, str(ROOT / "runs" / "readhesion_compare.py"), "--out", str(held)],
                          cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)},
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "exists and is not empty (earlier.csv)" in proc.stderr and "--force" in proc.stderr
    assert proc.stdout == ""
    assert sorted(p.name for p in held.iterdir()) == ["earlier.csv"]
