"""Writing results to disk: one run's folder, output-folder checks and atomic writes. Used by the
commands and by the studies; it knows nothing of the command line, but for the two options the example scripts
in ``runs/`` share (``add_out_options``, ``script_out``)."""
from __future__ import annotations

import errno
import json
import math
import os
from pathlib import Path

from .parameters import ConfigError


def json_safe(value):
    """``value`` with a non-finite float replaced by ``None`` (JSON has no NaN), also inside dicts and lists."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(json_safe(v) for v in value)
    return value


def atomic_write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename: never a half-written file."""
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def ran_params(result):
    """``result``'s parameters with ``simulation.solver`` the solver that ran (a study passes its solver
    apart from the parameters): the config written beside a result reproduces it."""
    params = result.params
    if params.simulation.solver == result.solver:
        return params
    if hasattr(params, "axles"):  # a vehicle: every axle carries the run's [simulation]
        import dataclasses
        return dataclasses.replace(params, axles=tuple(a.replace(simulation=dict(solver=result.solver))
                                                       for a in params.axles))
    return params.replace(simulation=dict(solver=result.solver))


def write_units(csv_path: Path, columns) -> None:
    """Write the sidecar ``<name>.units.csv`` of the time series ``csv_path``: one row per column, ``column,unit``
    (``timeseries.unit_of``); the series itself keeps its one header line, read unchanged by ``pd.read_csv``."""
    from .timeseries import unit_of
    csv_path = Path(csv_path)
    lines = ["column,unit"] + [f"{c},{unit_of(c)}" for c in columns]
    atomic_write(csv_path.with_name(csv_path.stem + ".units.csv"), "\n".join(lines) + "\n")


def write_run(out_dir: Path, result) -> None:
    """Write ``timeseries.csv`` with its units (``timeseries.units.csv``), ``config.toml`` (the resolved
    parameters with the solver that ran, ``to_toml``) and ``summary.json`` of ``result`` (one drive's or a
    vehicle's) into ``out_dir``; of an Exudyn run also ``exudyn.log``, Exudyn's console output during the run
    (``result.solver_log``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    streamed = result.extra.get("timeseries_file")
    if streamed is None or Path(streamed).resolve() != (out_dir / "timeseries.csv").resolve():
        write_series(result.timeseries, out_dir / "timeseries.csv")  # a streamed run has written it already
    (out_dir / "config.toml").write_text(ran_params(result).to_toml(), encoding="utf-8")
    write_units(out_dir / "timeseries.csv", result.timeseries.columns)
    summary = json_safe(result.summary())
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if result.solver_log is not None:
        head = (f"# Exudyn's console output during the {result.solver} run ({result.status})"
                + ("" if result.solver_log.strip() else ": Exudyn printed nothing") + "\n")
        (out_dir / "exudyn.log").write_text(head + result.solver_log, encoding="utf-8")


#: Values (rows × columns) of a time series above which writing its CSV gets a progress line: np.savetxt with
#: "%.17g" wrote 0.14 M values/s (100 000 × 27 random values in 19.4 s) under a load average of 15 on 2 cores.
LONG_WRITE_VALUES = 1_000_000


def write_series(ts, path, stream=None, poll=0.5):
    """``ts.write_csv(path)``; a long one (more than ``LONG_WRITE_VALUES`` values) with a progress line on
    ``stream`` (stderr): the file's size as it grows against the size its first rows predict, read every
    ``poll`` seconds by a thread while the writer works."""
    import io
    import threading

    import numpy as np

    from .results import Progress
    path = Path(path)
    if ts.data.size <= LONG_WRITE_VALUES:
        ts.write_csv(path)
        return
    sample = io.StringIO()
    np.savetxt(sample, ts.data[:: max(1, len(ts) // 200)][:200], delimiter=",", fmt="%.17g")
    expected = max(1, int(len(sample.getvalue()) / min(200, len(ts)) * len(ts)))
    bar = Progress(f"writing {path.name} ({len(ts)} rows, about {expected / 1e6:.0f} MB)", expected,
                   stream=stream, delay=0.0)
    stop = threading.Event()

    def watch():
        while not stop.wait(poll):
            try:
                bar.update(min(os.path.getsize(path), expected - 1))
            except OSError:
                pass
    watcher = threading.Thread(target=watch, name="csv-progress", daemon=True)
    watcher.start()
    try:
        ts.write_csv(path)
    finally:
        stop.set()
        watcher.join()
    bar.update(expected)
    bar.close()


#: Virtual file systems: a folder there is never a place for results.
VIRTUAL_ROOTS = ("/proc", "/sys", "/dev")


def check_writable(out_dir: Path, what: str = "--out") -> None:
    """Refuse an output folder that cannot be created or written: a symlink loop, a folder under /proc,
    /sys or /dev, or a path whose first existing parent is not a writable folder. Checked before any run."""
    out_dir = Path(out_dir)
    probe = out_dir
    for _ in range(256):
        try:
            os.stat(probe)
            break
        except FileNotFoundError:
            if probe.parent == probe:
                break
            probe = probe.parent
        except OSError as exc:  # ELOOP, ENOTDIR, EACCES
            raise ConfigError(f"{what} {str(out_dir)!r}: cannot write there ({str(probe)!r}: {exc.strerror}"
                              + ("; a symlink loop" if exc.errno == errno.ELOOP else "") + ")") from None
    try:
        real = Path(os.path.realpath(probe, strict=True))
    except (OSError, RuntimeError) as exc:
        raise ConfigError(f"{what} {str(out_dir)!r}: cannot write there ({exc})") from None
    for root in VIRTUAL_ROOTS:
        if real == Path(root) or Path(root) in real.parents:
            raise ConfigError(f"{what} {str(out_dir)!r}: {str(real)!r} is under {root}, a virtual file system; "
                              f"give a folder on a disk")
    if not probe.is_dir() or not os.access(probe, os.W_OK):
        raise ConfigError(f"{what} {str(out_dir)!r}: cannot write there ({str(probe)!r} is not a writable folder)")


def check_inputs_outside(out_dir: Path, inputs=(), what: str = "--out") -> None:
    """Refuse an output folder that holds (or is) one of the input files: writing results there could
    replace the user's file. Applies with --force too."""
    out_real = Path(os.path.realpath(out_dir))
    for item in inputs:
        if item is None:
            continue
        try:
            real = Path(os.path.realpath(item, strict=True))
        except (OSError, RuntimeError):
            continue  # the input's own check reports it
        if real == out_real or out_real in real.parents:
            raise ConfigError(f"{what} {str(out_dir)!r} holds the input file {str(item)!r}: results written there "
                              f"could replace it, even with --force; give another output folder")


def is_empty_folder(out_dir: Path) -> bool:
    """No folder, or one holding nothing but a run's claim (``CLAIM``: this run's own, or one a killed run left)."""
    out_dir = Path(out_dir)
    return not out_dir.exists() or (out_dir.is_dir() and all(p.name == CLAIM for p in out_dir.iterdir()))


def prepare_out(out_dir: Path, force: bool, inputs=(), what: str = "--out") -> None:
    """Refuse an output folder that cannot be written, one that holds an input file (always), or one with
    anything in it unless ``force``. Called by every command that writes, before any work."""
    out_dir = Path(out_dir)
    if out_dir.is_symlink() and not out_dir.exists():
        raise ConfigError(f"{what} {str(out_dir)!r} is a symbolic link to {os.readlink(out_dir)!r}, which does not "
                          f"exist: create the target folder, remove the link, or give another folder")
    check_writable(out_dir, what)
    check_inputs_outside(out_dir, inputs, what)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"{what} {str(out_dir)!r} is a file, not a folder: give a folder")
    if not is_empty_folder(out_dir) and not force:
        names = sorted(p.name for p in out_dir.iterdir())
        listed = ", ".join(names[:4]) + (", ..." if len(names) > 4 else "")
        raise ConfigError(f"{what} {str(out_dir)!r} exists and is not empty ({listed}): it may hold an earlier "
                          f"result; give a new or empty folder, or --force to write over it")


#: The most numbered folders ``default_out`` tries before it gives up.
MAX_NUMBERED = 10_000


def default_out(base: Path, force: bool = False) -> Path:
    """The folder a command writes to when no ``--out`` is given: ``base`` if it is new or empty (or with
    ``force``), else the first of ``base-2``, ``base-3``, ... that is new or empty. A repeated run, or a
    variant of it, never fails on an earlier result and never writes over it; a run started while another
    still computes takes the next number (the first holds its folder by a claim, ``CLAIM``, until it ends)."""
    base = Path(base)
    if force or _claim(base):
        return base
    for n in range(2, MAX_NUMBERED + 1):
        candidate = base.with_name(f"{base.name}-{n}")
        if _claim(candidate):
            return candidate
    raise ConfigError(f"{str(base)!r} and {base.name}-2 ... {base.name}-{MAX_NUMBERED} all hold results: give "
                      f"--out DIR, or clear old results")


def _free(folder: Path) -> bool:
    """A folder that does not exist (nor a dangling link by its name), or an empty one (no claim in it either)."""
    return (not os.path.lexists(folder)) or (folder.is_dir() and not any(folder.iterdir()))


#: The marker by which a run holds the default folder it chose until it ends (``default_out``): another run
#: started meanwhile sees the folder taken and numbers its own. Removed when the process ends.
CLAIM = ".running"


def _claim(folder: Path) -> bool:
    """Take ``folder`` for this run if it is free: made if new, then the claim created exclusively (two runs
    racing for one folder: one gets it, the other moves on). Released at the process's end (``_release``).
    A folder that cannot be made is returned as taken by nobody: ``prepare_out`` then says why."""
    if not _free(folder):
        return False
    made = not os.path.lexists(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        os.close(os.open(folder / CLAIM, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    except OSError:  # unwritable: the caller's prepare_out names the folder and the cause
        return True
    import atexit
    atexit.register(_release, folder.resolve(), made)
    return True


def _release(folder: Path, made: bool) -> None:
    """End a run's claim: the marker removed, and the folder too if this run made it and left it empty."""
    try:
        (folder / CLAIM).unlink(missing_ok=True)
        if made and not any(folder.iterdir()):
            folder.rmdir()
    except OSError:  # the folder went away, or another process wrote into it: nothing to undo
        pass


def short_hash(spec) -> str:
    """Eight hex digits of the SHA-256 of ``spec`` (anything JSON can write) with sorted keys: names a
    default folder after what was run, so that the same run finds its folder again."""
    import hashlib
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode("utf-8")).hexdigest()[:8]


def add_out_options(parser, base) -> None:
    """Add ``--out`` and ``--force`` to an example script's ``argparse`` parser, as the commands have them:
    without ``--out`` the script writes to ``base`` (``out/<script>``), numbered -2, -3, ... where it holds a
    result (``default_out``); an explicit non-empty ``--out`` is refused unless ``--force``. ``script_out``
    reads them."""
    parser.add_argument("--out", metavar="DIR", help=f"output folder (default: {base}, numbered -2, -3, ... if it "
                                                     f"holds a result); must be new or empty")
    parser.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    parser.set_defaults(out_base=str(base))


def script_out(parser, args, inputs=()) -> Path:
    """The output folder of an example script whose ``parser`` has ``add_out_options``: ``--out``, or the
    numbered default. Checked as the commands check theirs (``prepare_out``, the same words), before any work:
    a refusal is the parser's error (exit 2). Created at once and said first: "output folder: ...". A default
    folder is held by this run's claim until it ends (``default_out``): a run started meanwhile numbers its own."""
    base = Path(args.out_base)
    try:
        out = Path(args.out) if args.out else default_out(base, args.force)
        prepare_out(out, args.force, inputs=inputs)
    except ConfigError as exc:
        parser.error(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    held = f", as {base} holds an earlier result" if not args.out and out != base else ""
    print(f"output folder: {out}{held}" + ("" if args.out else " (--out DIR to choose)"), flush=True)
    return out
