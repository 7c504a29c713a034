"""The README's commands, as a newcomer pastes them in order on a fresh clone (issue 24).

The quick tests read every command out of the README's code blocks and check it without running it: each
``wheelset-drive`` command parses with the command's own parser and loads its config with its ``--set``
overrides, every file it names exists in the repository or is written by an earlier command, and no command's
output folder already holds an earlier command's result (the default folders are resolved as the commands
resolve them, in a scratch folder where each earlier command's folder is filled in turn). The slow test runs
them all, in order, in a fresh copy of the repository. The documented columns are checked against
``models.timeseries.COLUMNS``.
"""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from models import timeseries
from models.cli import build_parser, output_folder

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
#: Commands of the set-up block that make the environment, not results: checked for being there, not run.
SETUP = ("python3 -m venv", "source ", "pip install", "python -m pytest", ".venv/bin/")


def code_blocks(text, lang):
    """The code blocks of ``lang`` in a markdown text, each with whether an HTML comment
    ``<!-- readme-test: fragment -->`` just before it says it is a fragment (not a whole program)."""
    blocks = []
    for m in re.finditer(r"(<!-- readme-test: fragment -->\s*)?^```" + lang + r"\n(.*?)^```", text, re.S | re.M):
        blocks.append((m.group(2), m.group(1) is not None))
    return blocks


def shell_commands(text):
    """Each command of the README's bash blocks, in order: its argument list (comments dropped, lines joined at
    a trailing backslash, ``a && b`` split into two)."""
    commands = []
    for block, _ in code_blocks(text, "bash"):
        for line in block.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            while words:
                cut = words.index("&&") if "&&" in words else len(words)
                commands.append(words[:cut])
                words = words[cut + 1:]
    return commands


def _is_setup(argv):
    joined = " ".join(argv)
    return any(joined.startswith(s) for s in SETUP)


README_TEXT = README.read_text(encoding="utf-8")
COMMANDS = shell_commands(README_TEXT)
CLI = [argv for argv in COMMANDS if argv[0] == "wheelset-drive"]


def test_the_readme_has_its_commands_and_the_set_up_says_how_to_activate_the_venv():
    """The set-up block makes the venv, activates it, installs and runs: a later bare ``wheelset-drive`` or
    ``python`` then runs in the venv."""
    assert len(CLI) >= 20, f"only {len(CLI)} wheelset-drive commands found in README.md's bash blocks"
    first = [" ".join(c) for c in COMMANDS[:4]]
    assert first[0].startswith("python3 -m venv .venv"), first
    assert first[1] == "source .venv/bin/activate", first
    assert first[2].startswith("pip install -e"), first
    assert first[3] == "wheelset-drive paper", first


@pytest.mark.parametrize("argv", CLI, ids=[" ".join(a)[:70] for a in CLI])
def test_each_readme_command_parses_and_its_config_loads(argv, monkeypatch):
    """Parsed by the command's own parser (an unknown option or a bad value exits), and its config with its
    ``--set`` overrides loads (a misspelt key is refused)."""
    from models.parameters import loads_config
    from models.vehicle import load_drive_or_vehicle
    try:
        args = build_parser().parse_args(argv[1:])
    except SystemExit as exc:
        pytest.fail(f"{' '.join(argv)}: refused by the parser (exit {exc.code})")
    config = getattr(args, "config", None)
    if config is not None:
        assert (ROOT / config).is_file(), f"{' '.join(argv)}: {config} is not in the repository"
    if args.command == "detect":
        return  # its config only gives the band; its input is checked by the sequence test
    sets = list(args.set or [])
    monkeypatch.chdir(ROOT)
    if config is None:
        loads_config("", sets)
    else:
        load_drive_or_vehicle(config, sets)


def test_every_file_a_readme_command_names_exists_or_an_earlier_command_writes_it():
    """Scripts and configs are in the repository, ``--write`` does not name one; an input under out/ (``detect out/asym/timeseries.csv``) is
    in the folder an earlier command writes."""
    written = []
    for argv in COMMANDS:
        if argv[0] == "python" and argv[1] != "-m":
            assert (ROOT / argv[1]).is_file(), f"{' '.join(argv)}: {argv[1]} is not in the repository"
        if argv[0] != "wheelset-drive":
            continue
        args = build_parser().parse_args(argv[1:])
        for name in ("config", "signals"):
            path = getattr(args, name, None)
            if path is None:
                continue
            if path.startswith("out/"):
                assert str(Path(path).parent) in written, f"{' '.join(argv)}: no earlier command writes {path}"
            else:
                assert (ROOT / path).is_file(), f"{' '.join(argv)}: {path} is not in the repository"
        if getattr(args, "write", None):  # calibrate --write FILE: refused where FILE exists (the shipped configs)
            assert not (ROOT / args.write).exists(), f"{' '.join(argv)}: --write {args.write} is a shipped file"
        if getattr(args, "out", None):
            written.append(args.out)


def test_no_readme_command_writes_into_an_earlier_commands_folder(tmp_path, monkeypatch):
    """In order, in a scratch folder: each command's output folder (``--out``, or the default the command
    resolves: numbered where taken, a sweep's own by its hash) is new, or, for a sweep, the same sweep's
    (it resumes). Each folder is then filled as the command would fill it."""
    monkeypatch.chdir(tmp_path)
    for sub in ("runs",):
        (tmp_path / sub).symlink_to(ROOT / sub)
    owner = {}
    for argv in CLI:
        args = build_parser().parse_args(argv[1:])
        out = output_folder(args, announce=False)
        key = " ".join(argv)
        if out in owner:
            same_sweep = args.command == "sweep" and owner[out] == key
            assert same_sweep, f"{key!r} writes into {out}, which {owner[out]!r} wrote (without --force)"
        owner[out] = key
        out.mkdir(parents=True, exist_ok=True)
        (out / "result").write_text(key)


def test_repeating_a_readme_command_takes_a_new_folder(tmp_path, monkeypatch):
    """The same command twice without --out: the second run's folder is another, numbered one."""
    monkeypatch.chdir(tmp_path)
    args = build_parser().parse_args(["simulate", "runs/base.toml"])
    first = output_folder(args, announce=False)
    first.mkdir(parents=True, exist_ok=True)  # held by the run's claim already
    (first / "timeseries.csv").write_text("t\n")
    second = output_folder(args, announce=False)
    assert first == Path("out/base") and second == Path("out/base-2")
    forced = build_parser().parse_args(["simulate", "runs/base.toml", "--force"])
    assert output_folder(forced, announce=False) == first  # --force without --out: the default, written over


def test_the_readme_and_docs_cite_no_path_a_clone_lacks():
    """The paper is cited by its title; nothing points to the authors' shared folders outside the repository."""
    for path in [README, *DOCS]:
        text = path.read_text(encoding="utf-8")
        bad = re.findall(r"[\w./]*shared/(?:paper|MODEL-NOTES|STYLE)[\w./-]*|\.\./shared\S*", text)
        assert not bad, f"{path.name} points outside the repository: {bad}"


def test_python_blocks_compile():
    for block, _ in code_blocks(README_TEXT, "python"):
        compile(block, "README.md", "exec")


# ---------------------------------------------------------------------------------------------- columns

def test_the_documented_column_table_is_the_codes():
    """docs/outputs.md lists one drive's columns in the order of ``COLUMNS`` with the units of ``UNITS``."""
    text = (ROOT / "docs" / "outputs.md").read_text(encoding="utf-8").split("## The time series")[1].split("\n## ")[0]
    rows = re.findall(r"^\| `(\w+)` \| ([^|]+?) \|", text, re.M)
    assert [name for name, _ in rows] == list(timeseries.COLUMNS)
    assert {name: unit for name, unit in rows} == {c: timeseries.UNITS[c] for c in timeseries.COLUMNS}


def test_every_column_count_in_the_readme_and_docs_is_the_codes():
    """A sentence that counts the time series' columns gives ``len(COLUMNS)``."""
    n = len(timeseries.COLUMNS)
    for path in [README, *DOCS]:
        text = path.read_text(encoding="utf-8")
        for sentence in re.split(r"(?<=[.;:])\s", text):
            if "COLUMNS" in sentence or "time series" in sentence or "timeseries.csv" in sentence:
                for count in re.findall(r"\b(\d+) columns\b", sentence):
                    assert int(count) == n, f"{path.name}: {count} columns, COLUMNS has {n}: {sentence[:160]!r}"


def test_the_units_sidecar_gives_every_columns_unit(tmp_path):
    """``write_units`` beside a drive's and a vehicle's series: one row per column, in order, its unit."""
    import csv

    from models.output import write_units
    cols = timeseries.vehicle_columns(["axle1", "axle2"])
    write_units(tmp_path / "timeseries.csv", cols)
    with open(tmp_path / "timeseries.units.csv", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["column", "unit"]
    assert [r[0] for r in rows[1:]] == list(cols)
    units = dict(rows[1:])
    assert units["axle2.twist"] == "rad" and units["axle1.N_r"] == "N" and units["V"] == "m/s"
    assert units["axle1.T_axle_l"] == "Nm" and units["axle2.i_s_alpha"] == "A"


# ---------------------------------------------------------------------------------------------- the run

def _fresh_copy(dest: Path) -> Path:
    """The repository's tracked files (what a clone has) copied to ``dest``."""
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        files = [f for f in listed.decode().split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*")
                 if p.is_file() and not {".git", ".venv", "out", "__pycache__"} & set(p.relative_to(ROOT).parts)]
    for f in files:
        if (ROOT / f).is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, dest / f)
    return dest


#: the whole README run had not finished after 50 min on the loaded 2-core machine (three paper studies, the
#: TRAXX run-up, the backlash variants, two sweeps): beyond CI's budget with the suite, so it runs when asked
README_RUN = os.environ.get("WHEELSET_DRIVE_README_RUN") == "1"


@pytest.mark.slow
@pytest.mark.skipif(not README_RUN, reason="runs every README command (about 10 min idle, far longer under load; docs/performance.md): set WHEELSET_DRIVE_README_RUN=1")
def test_the_readme_runs_in_order_on_a_fresh_copy(tmp_path):
    """Every command of the README, in order, in a fresh copy, as the activated venv runs them: ``wheelset-drive``
    is this interpreter's ``-m models.cli``, ``python`` this interpreter; the set-up commands (venv, install,
    pytest) are left out. Every command succeeds, and nothing is written twice: each folder a command writes
    is new (a sweep run again resumes in its own). Then the whole Python blocks run."""
    clone = _fresh_copy(tmp_path / "clone")
    env = {**os.environ, "PYTHONPATH": str(clone), "MPLBACKEND": "Agg"}
    failures, seen = [], set()
    for argv in COMMANDS:
        if _is_setup(argv):
            continue
        run = ([sys.executable, "-m", "models.cli"] + argv[1:] if argv[0] == "wheelset-drive"
               else [sys.executable] + argv[1:] if argv[0] == "python" else argv)
        before = {p for p in (clone / "out").glob("*")} if (clone / "out").exists() else set()
        proc = subprocess.run(run, cwd=clone, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            failures.append(f"{' '.join(argv)}: exit {proc.returncode}: {proc.stderr[-600:]}")
        said = re.search(r"^output folder: (\S+)", proc.stdout, re.M)
        folder = said.group(1).rstrip(",") if said else (argv[argv.index("--out") + 1] if "--out" in argv else None)
        if folder is not None:
            assert folder not in seen or "-sweep-" in folder, f"{' '.join(argv)}: {folder} written twice"
            seen.add(folder)
        after = {p for p in (clone / "out").glob("*")} if (clone / "out").exists() else set()
        seen |= {str(p.relative_to(clone)) for p in after - before}
    for block, fragment in code_blocks(README_TEXT, "python"):
        if fragment:
            continue
        proc = subprocess.run([sys.executable, "-c", block], cwd=clone, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            failures.append(f"python block {block[:60]!r}: {proc.stderr[-600:]}")
    assert not failures, "\n".join(failures)


# ---------------------------------------------------------------------------------------------- the quick subset

def test_every_slow_test_entry_names_a_test_that_exists():
    """An entry of tests/slow_tests.txt that names no test (renamed, removed) would silently put a slow test
    back into the quick subset: each names a test module, or a test function defined in it."""
    import ast

    from conftest import slow_test_ids
    ids = slow_test_ids()
    assert ids, "tests/slow_tests.txt lists no test"
    for entry in sorted(ids):
        module, _, name = entry.partition("::")
        path = ROOT / module
        assert path.is_file() and path.name.startswith("test_"), f"slow_tests.txt: {entry}: no test module {module}"
        if name:
            defined = {n.name for n in ast.parse(path.read_text(encoding="utf-8")).body
                       if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
            assert name.split("[", 1)[0] in defined, f"slow_tests.txt: {entry}: no test {name} in {module}"


# ---------------------------------------------------------------------------------------------- config.toml

def test_a_runs_config_toml_runs_the_same_run_again(tmp_path, monkeypatch):
    """``simulate`` with ``--solver`` and ``--set``, then ``simulate`` of the folder's config.toml: the same
    time series, byte for byte, and the config names the solver that ran."""
    from models.cli import main
    monkeypatch.chdir(tmp_path)
    base = str(ROOT / "runs" / "base.toml")
    assert main(["simulate", base, "--solver", "reference", "--set", "simulation.t_end=0.05", "--set",
                 "drivetrain.c2=80", "--out", "first", "--quiet", "--no-plot"]) == 0
    assert 'solver = "reference"' in (tmp_path / "first" / "config.toml").read_text()
    assert main(["simulate", "first/config.toml", "--out", "again", "--quiet", "--no-plot"]) == 0
    assert (tmp_path / "first" / "timeseries.csv").read_bytes() == (tmp_path / "again" / "timeseries.csv").read_bytes()


def test_the_written_config_carries_the_solver_that_ran_not_the_configs():
    """A study passes its solver apart from the parameters (``paper`` runs exudyn-rk4 on a config that says
    reference): ``ran_params`` gives the parameters with the solver of the result, for a drive and a vehicle."""
    from types import SimpleNamespace

    from models import DriveParameters
    from models.output import ran_params
    from models.parameters import loads_config
    p = DriveParameters()
    assert p.simulation.solver == "reference"
    ran = ran_params(SimpleNamespace(params=p, solver="exudyn-rk4"))
    assert ran.simulation.solver == "exudyn-rk4"
    assert loads_config(ran.to_toml(), []).simulation.solver == "exudyn-rk4"
    assert ran.replace(simulation=dict(solver="reference")).to_toml() == p.to_toml()  # nothing else changed
    from models.vehicle import load_vehicle_config
    v = load_vehicle_config(str(ROOT / "runs" / "locomotive_bobo.toml"), ['simulation.solver="reference"'])
    ran_v = ran_params(SimpleNamespace(params=v, solver="exudyn-implicit"))
    assert [a.simulation.solver for a in ran_v.axles] == ["exudyn-implicit"] * len(v.axles)
    assert 'solver = "exudyn-implicit"' in ran_v.to_toml()
