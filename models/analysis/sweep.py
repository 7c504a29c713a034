"""Resumable parameter sweeps on a process pool or a Dask cluster (``wheelset-drive sweep``).

Each variant is keyed by the SHA-256 of its resolved config (``DriveParameters.to_toml``). A finished
variant lives in ``DIR/variants/<key>/summary.json`` (and ``timeseries.csv`` on request), written
atomically as soon as it finishes, so an interrupted sweep (Ctrl-C, a killed process) loses no finished
variant and a rerun skips them. ``DIR/sweep.csv`` holds one row per variant with the varied parameters
as columns; it is rewritten after every finished variant (after every finished batch on the batched path:
``run_sweep(batch=True)``, the default with the reference solver) and once more when the sweep stops (also on
Ctrl-C). ``DIR/sweep.json`` records the sweep's spec (the ``--param`` specs, the solver and the hash of
the base config): a rerun with the same spec resumes, a different one is refused unless ``force``.
A resume reuses a variant only if its record is complete: with ``keep_timeseries`` its
``timeseries.csv`` must hold the rows its summary counts.
"""
from __future__ import annotations

import csv
import hashlib
import itertools
import json
import os
import sys
import time
from pathlib import Path

from ..output import atomic_write, is_empty_folder, json_safe, write_units
from ..parameters import ConfigError
from ..parameters.errors import check_flag
from .ranges import parse_range, resolve_name

#: Documented limits (docs/hardening.md); beyond them a sweep needs ``allow_large`` (``--allow-large``).
MAX_VARIANTS = 10_000
MAX_SWEEP_SECONDS = 24 * 3600.0
BYTES_PER_VARIANT = 16 * 1024  # a DriveParameters and its row, held while the sweep runs

SUMMARY_COLUMNS = ("status", "error", "P_el_kW", "E_el_kWs", "twist_amplitude_rad", "twist_frequency_Hz",
                   "omega_motor_mean_rad_per_s", "T_motor_mean_Nm", "slip_l_mean", "steps", "wall_time_s")


def parse_param(spec: str):
    """``NAME=v1,v2,...`` or ``NAME=start:stop:n``; NAME may join keys with ``+`` (``k2+k3=1e7,2e7``
    sets both to each value). Returns (list of (section, key), list of values)."""
    if "=" not in spec:
        raise ConfigError(f"--param {spec!r}: expected NAME=v1,v2,... or NAME=start:stop:n")
    lhs, rhs = spec.split("=", 1)
    keys = [resolve_name(n) for n in lhs.split("+")]
    rhs = rhs.strip()
    if not rhs:
        raise ConfigError(f"--param {spec!r}: no values")
    if ":" in rhs:
        values = parse_range(rhs, f"--param {spec!r}")
    else:
        values = []
        for item in rhs.split(","):
            item = item.strip()
            if not item:
                raise ConfigError(f"--param {spec!r}: empty value in the list")
            try:
                values.append(float(item))
            except ValueError:
                values.append(item)  # a word, e.g. adhesion=dry,wet
    return keys, values


def count_variants(param_specs) -> int:
    """The number of variants of the ``--param`` specs, without building any."""
    n = 1
    for spec in param_specs:
        n *= len(parse_param(spec)[1])
    return n


def check_sweep_size(base, param_specs, jobs=1, allow_large=False, solver=None):
    """Refuse a sweep beyond the documented limits (``MAX_VARIANTS``, ``MAX_SWEEP_SECONDS`` estimated)
    unless ``allow_large``, and beyond the machine's memory always. Returns (variants, seconds)."""
    from ..checks import _fmt_bytes, _fmt_seconds, estimate, memory_available
    check_flag("check_sweep_size", "allow_large", allow_large)
    n = count_variants(param_specs)
    per_run = estimate(base, solver)[3]
    seconds = n * per_run / max(1, jobs)
    what = (f"--param {' '.join(param_specs)}: {n} variants, estimated {_fmt_seconds(seconds)} on {jobs} "
            f"process(es) ({_fmt_seconds(per_run)} per run of the base config)")
    need = n * BYTES_PER_VARIANT
    if need > 0.8 * memory_available():
        raise ConfigError(f"{what}: needs about {_fmt_bytes(need)} of memory to hold the variants, more than the "
                          f"{_fmt_bytes(memory_available())} available; split the sweep")
    if n > MAX_VARIANTS and not allow_large:
        raise ConfigError(f"{what}: more than the limit of {MAX_VARIANTS} variants; use fewer values, or pass "
                          f"--allow-large (allow_large=True)")
    if seconds > MAX_SWEEP_SECONDS and not allow_large:
        raise ConfigError(f"{what}: longer than the limit of {_fmt_seconds(MAX_SWEEP_SECONDS)}; use fewer values "
                          f"or a shorter simulation.t_end, or pass --allow-large (allow_large=True)")
    return n, seconds


def variants(base, param_specs, allow_large=False, jobs=1):
    """The Cartesian product of the ``--param`` specs: list of (columns dict, DriveParameters).
    Every variant is validated here, before any run; the number is checked before any is built."""
    if not param_specs:
        raise ConfigError("empty sweep: give at least one --param NAME=values")
    check_sweep_size(base, param_specs, jobs, allow_large=allow_large)
    axes = [parse_param(spec) for spec in param_specs]
    seen = set()
    for keys, _ in axes:
        for k in keys:
            if k in seen:
                raise ConfigError(f"--param: {k[0]}.{k[1]} is swept twice")
            seen.add(k)
    out = []
    for combo in itertools.product(*(values for _, values in axes)):
        over, columns = {}, {}
        for (keys, _), value in zip(axes, combo):
            for section, key in keys:
                v = value
                if key == "pole_pairs" and isinstance(v, float) and v.is_integer():
                    v = int(v)
                over.setdefault(section, {})[key] = v
                columns[f"{section}.{key}"] = v
        try:
            params = base.replace(**over)
        except ConfigError as exc:
            raise ConfigError(f"variant {columns}: {exc}") from None
        out.append((columns, params))
    if not out:
        raise ConfigError("empty sweep: the --param values give no variant")
    return out


def variant_key(params) -> str:
    return hashlib.sha256(params.to_toml().encode("utf-8")).hexdigest()[:16]


def run_variant(key, params, solver, keep_timeseries):
    """Run one variant; never raises. Returns a plain dict (picklable, for processes and Dask)."""
    import warnings

    from ..simulate import SimulationDiverged, simulate
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = simulate(params, solver, progress=False)
            status, error = "ok", ""
        except SimulationDiverged as exc:
            result, status, error = exc.result, "diverged", str(exc)
        except Exception as exc:  # recorded in the variant's row; the sweep goes on
            return {"key": key, "status": "failed", "error": f"{type(exc).__name__}: {exc}", "summary": {},
                    "timeseries": None}
    summary = result.summary()
    summary["status"], summary["message"] = status, error
    if caught:
        summary["warnings"] = [str(w.message) for w in caught]
    return {"key": key, "status": status, "error": error, "summary": summary,
            "timeseries": result.timeseries.data if keep_timeseries else None}


class Sweep:
    """A sweep's folder: which variants are done, saving one, writing ``sweep.csv``."""

    def __init__(self, out_dir: Path, rows):
        self.out = Path(out_dir)
        self.rows = rows  # list of (key, columns, params)
        (self.out / "variants").mkdir(parents=True, exist_ok=True)
        self.summaries = {}  # key -> summary record, read once, then kept up to date in memory
        self._written = 0.0
        for key, _, _ in rows:
            path = self.out / "variants" / key / "summary.json"
            if key not in self.summaries and path.exists():
                try:
                    self.summaries[key] = json.loads(path.read_text())
                except (OSError, ValueError):
                    pass

    def done(self, key, keep_timeseries=False, params=None):
        """Finished: ok, or diverged (a rerun would diverge the same way). Failed variants run again. With
        ``keep_timeseries`` the variant's ``timeseries.csv`` must exist and hold the rows its summary
        counts (a truncated file is not complete)."""
        record = self.summaries.get(key, {})
        if record.get("status") not in ("ok", "diverged"):
            return False
        if not keep_timeseries:
            return True
        path = self.out / "variants" / key / "timeseries.csv"
        expected = record.get("timeseries_rows")
        if expected is None and params is not None and record.get("t_end_s") is not None:
            expected = int(round(record["t_end_s"] / params.simulation.output_dt)) + 1
        return expected is not None and csv_rows(path) == expected

    def save(self, params, outcome):
        from ..timeseries import TimeSeries
        d = self.out / "variants" / outcome["key"]
        d.mkdir(parents=True, exist_ok=True)
        atomic_write(d / "config.toml", params.to_toml())
        record = {"status": outcome["status"], "error": outcome["error"],
                  **{k: json_safe(v) for k, v in outcome["summary"].items()}}
        if outcome["timeseries"] is not None:
            tmp = d / "timeseries.csv.tmp"
            TimeSeries(outcome["timeseries"]).write_csv(tmp)
            os.replace(tmp, d / "timeseries.csv")
            write_units(d / "timeseries.csv", TimeSeries(outcome["timeseries"]).columns)
            record["timeseries_rows"] = int(len(outcome["timeseries"]))
        atomic_write(d / "summary.json", json.dumps(record, indent=2) + "\n")  # last: marks the variant done
        self.summaries[outcome["key"]] = record

    def write_table(self, every=0.0):
        """Rewrite ``sweep.csv``; with ``every`` > 0 only if the last write is older than that [s]."""
        now = time.monotonic()
        if every and now - self._written < every:
            return
        self._written = now
        varied = list(self.rows[0][1])
        lines = []
        for key, columns, _ in self.rows:
            summary = self.summaries.get(key, {"status": "pending"})
            lines.append([key] + [columns[c] for c in varied] + [summary.get(c, "") for c in SUMMARY_COLUMNS])
        tmp = self.out / "sweep.csv.tmp"
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["key"] + varied + list(SUMMARY_COLUMNS))
            for line in lines:
                w.writerow([repr(v) if isinstance(v, float) else ("" if v is None else v) for v in line])
        os.replace(tmp, self.out / "sweep.csv")


def csv_rows(path) -> int:
    """Data rows of a CSV file with a header (-1 if it cannot be read); a last line without its newline
    (a file cut off while written) does not count."""
    try:
        n = 0
        with open(path, "rb") as fh:
            while True:
                block = fh.read(1 << 20)
                if not block:
                    break
                n += block.count(b"\n")
        return n - 1
    except OSError:
        return -1


def sweep_spec(base, param_specs, solver) -> dict:
    """What makes two sweeps the same sweep: the ``--param`` specs, the solver and the base config."""
    return {"param": list(param_specs), "solver": solver,
            "base_config_sha256": hashlib.sha256(base.to_toml().encode("utf-8")).hexdigest()}


def prepare_sweep_out(out_dir, spec, force=False):
    """Refuse to write a sweep into a folder that holds another sweep (a different ``sweep.json``) or
    anything else, unless ``force``; the same sweep resumes. Writes ``sweep.json``."""
    out = Path(out_dir)
    record = out / "sweep.json"
    if record.exists():
        try:
            old = json.loads(record.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = None
        if old != spec and not force:
            diff = [k for k in spec if old is None or old.get(k) != spec[k]]
            shown = {k: (old or {}).get(k) for k in diff}
            raise ConfigError(f"--out {str(out)!r} holds a different sweep ({', '.join(diff)} differ: there "
                              f"{shown}, here { {k: spec[k] for k in diff} }); its sweep.csv would be replaced. "
                              f"Give another --out, rerun the same sweep to resume it, or --force to replace it")
    elif not is_empty_folder(out) and not force:
        raise ConfigError(f"--out {str(out)!r} exists, is not empty and holds no sweep (no sweep.json): give a new or "
                          f"empty folder, or --force to write the sweep there")
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(record, json.dumps(spec, indent=2) + "\n")


def run_sweep(base, param_specs, out_dir, solver, jobs=None, keep_timeseries=False, scheduler=None,
              dask_local=None, progress=True, force=False, allow_large=False, batch=True, plot=True):
    """Run (or resume) a sweep. Returns (rows, counts) with counts of run, skipped and failed variants.
    Refuses (before any run) a sweep beyond the size limits, and a folder holding a different sweep
    unless ``force``. ``batch``: with the reference solver, the variants that share a kernel combination
    (``models.reference.batch_key``) run together in the batched kernel, in chunks of up to ``BATCH_SIZE``
    (the same results as one at a time); ``False``: every variant alone (``run_variant``). ``plot``: draw
    ``sweep.png``, the figures of merit against the varied parameters (``sweep_figures``), when the sweep ends."""
    from .study import effective_jobs
    check_sweep_size(base, param_specs, jobs or 1, allow_large, solver)
    table = [(variant_key(p), cols, p) for cols, p in variants(base, param_specs, allow_large, jobs or 1)]
    unique = {}
    for key, cols, p in table:
        unique.setdefault(key, (cols, p))
    columns = {key: cols for key, cols, _ in table}
    # the batched path (reference solver): variants sharing a kernel combination are advanced together; the
    # worker processes are forked once, after the kernels are loaded, and do the pre-run checks too
    batches = _batch_groups(unique, solver, progress) if solver == "reference" and batch else {}
    pool = None
    try:
        if batches and not (scheduler or dask_local) and (jobs or 1) > 1 and _worth_a_pool(unique):
            pool = _fork_pool(effective_jobs(jobs, len(unique)))
        checks = _pre_run_checks(unique, solver, allow_large, pool, jobs or 1)
        for key in unique:  # the first failing variant in order, before any run
            if checks[key][0]:
                raise ConfigError(f"variant {columns[key]}: {checks[key][0]}")
        if scheduler:
            probe_scheduler(scheduler)  # before the folder is touched
        out = _run_checked(base, param_specs, out_dir, solver, jobs, keep_timeseries, scheduler, dask_local,
                           progress, force, table, unique, batches, checks, pool)
    except KeyboardInterrupt:  # the workers ignore Ctrl-C: end them rather than wait for their batches
        if pool is not None:
            from .study import end_pool
            end_pool(pool)
        raise
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    if plot:
        drawn = _draw(out_dir, param_specs, solver)
        if progress and drawn:
            print(f"sweep: figures of merit against the varied parameters in {drawn}", file=sys.stderr)
    return out


def _draw(out_dir, param_specs, solver):
    """``sweep.png`` from ``sweep.csv`` (``sweep_figures.sweep_figure``), titled with the ``--param`` specs and
    the solver; each ``--param`` one axis (the first key it sets). Returns its path, or None."""
    from .sweep_figures import sweep_figure
    rows = sweep_summary(out_dir)
    varied = [[f"{section}.{key}" for section, key in parse_param(spec)[0]] for spec in param_specs]
    title = f"sweep of {len(rows)} variants ({solver}): " + "; ".join(f"--param {s}" for s in param_specs)
    path = Path(out_dir) / "sweep.png"
    return path if rows and sweep_figure(rows, varied, path, title) else None


def _run_checked(base, param_specs, out_dir, solver, jobs, keep_timeseries, scheduler, dask_local, progress, force,
                 table, unique, batches, checks, pool):
    from .study import StudyProgress, run_parallel
    prepare_sweep_out(out_dir, sweep_spec(base, param_specs, solver), force)
    sweep = Sweep(out_dir, table)
    todo = [(key, p) for key, (cols, p) in unique.items() if not sweep.done(key, keep_timeseries, p)]
    skipped = len(unique) - len(todo)
    if progress and skipped:
        print(f"sweep: {skipped} of {len(unique)} variants already complete, {len(todo)} to run", file=sys.stderr)
    sweep.write_table()
    bar = StudyProgress("sweep", max(len(todo), 1), enabled=progress and bool(todo))
    failed = 0
    by_key = dict(todo)

    class _Named(dict):
        @property
        def name(self):
            return self["key"]

        @property
        def ok(self):
            return self["status"] == "ok"

    def finish(outcome):
        nonlocal failed
        outcome = _Named(outcome)
        sweep.save(by_key[outcome["key"]], outcome)
        failed += 0 if outcome.ok else 1
        bar.step(outcome)

    def died(task):
        return {"key": task[0], "status": "failed", "summary": {}, "timeseries": None,
                "error": "the worker process died while running this variant"}

    def finish_table(outcome):
        finish(outcome)
        sweep.write_table()  # current after every finished variant

    def finish_chunk(outcomes):
        for outcome in outcomes:
            finish(outcome)
        sweep.write_table()  # current after every finished batch

    # the batches: variants of one batch key in chunks (on Dask cut by the cluster's threads, sweep_dask); the
    # others one at a time
    groups = [items for items in ([(key, by_key[key]) for key in keys if key in by_key] for keys in batches.values())
              if items]
    chunks = []
    n_workers = 1 if pool is None else pool._max_workers
    for items in groups:
        size = max(1, min(BATCH_SIZE, -(-len(items) // (2 * n_workers))))
        chunks += [items[i:i + size] for i in range(0, len(items), size)]
    batched_keys = {key for chunk in chunks for key, _ in chunk}
    alone = [(key, p) for key, p in todo if key not in batched_keys]
    used = set()
    try:
        if not todo:
            pass
        elif scheduler or dask_local:
            from .sweep_dask import run_dask
            used = run_dask(todo, solver, keep_timeseries, scheduler, dask_local, finish_chunk, groups, checks,
                            BATCH_SIZE, _connect, (run_batch, run_variant))
        else:
            if chunks:
                _run_batches(chunks, solver, keep_timeseries, checks, pool, finish_chunk, finish_table, died)
            if alone:
                run_parallel(_worker, [(key, p, solver, keep_timeseries) for key, p in alone], jobs or 1,
                             finish_table, died)
    finally:
        sweep.write_table()  # also on Ctrl-C: the finished variants are listed as finished
    counts = {"run": len(todo), "skipped": skipped, "failed": failed, "variants": len(unique)}
    if scheduler or dask_local:
        counts["dask_workers"] = len(used)  # the workers that ran a task
    return table, counts


#: Variants per batch at most (each holds its time series in memory until the batch is done).
BATCH_SIZE = 64

#: Estimated work [s] below which a batched sweep runs in this process: forking the workers and sending them
#: the batches costs about 0.03-0.05 s (benchmarks/bench_sweep.py, a 2-variant sweep with --jobs 1 and 2).
POOL_MIN_WORK = 0.1
#: The estimate's parts, measured on the reference (benchmarks/bench_reference.py, bench_sweep.py): the pre-run
#: checks of a variant [s], an RK4 step of the batched kernel [s].
CHECK_TIME, STEP_TIME = 2e-3, 3e-7


def _worth_a_pool(unique):
    """Whether the variants' estimated work (checks and steps) is worth a process pool."""
    from ..results import run_steps
    work = 0.0
    for _, p in unique.values():
        work += CHECK_TIME + STEP_TIME * run_steps(p)[0]
        if work >= POOL_MIN_WORK:
            return True
    return False


def _batch_groups(unique, solver, progress=False):
    """{batch key: [variant keys]} of the variants the batched kernel can take (``reference.batch_key``),
    groups of at least two; the kernels of every group are loaded here, before any worker forks."""
    from .. import reference
    groups = {}
    for key, (_, p) in unique.items():
        try:
            bkey = reference.batch_key(p)
        except Exception:  # left to the one-at-a-time run, which reports it
            bkey = None
        if bkey is not None:
            groups.setdefault(bkey, []).append(key)
    groups = {k: v for k, v in groups.items() if len(v) > 1}
    for bkey in groups:
        reference.load_batched(bkey, progress)
    return groups


def _fork_pool(jobs):
    """A process pool whose workers fork from this process (the kernels already loaded), ending with it."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from .study import worker_init
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context(method),
                               initializer=worker_init, initargs=(os.getpid(),))


def check_variants(items, solver, allow_large):
    """``check_run`` of each (key, params): {key: (error or "", summary flags, warning texts)}."""
    from ..checks import check_run
    out = {}
    for key, p in items:
        try:
            c = check_run(p, solver, allow_large=allow_large, emit=False)
            out[key] = ("", dict(c.summary_flags), list(c.warnings), bool(c.stream))
        except ConfigError as exc:
            out[key] = (str(exc), {}, [], False)
    return out


def _pre_run_checks(unique, solver, allow_large, pool, jobs):
    """The pre-run checks of every variant, before any run (~2 ms each): in ``pool`` if there is one."""
    items = [(key, p) for key, (_, p) in unique.items()]
    if pool is None or len(items) < 8:
        return check_variants(items, solver, allow_large)
    size = -(-len(items) // (4 * pool._max_workers))
    futures = [pool.submit(check_variants, items[i:i + size], solver, allow_large) for i in range(0, len(items), size)]
    out = {}
    for fut in futures:
        out.update(fut.result())
    return out


def run_batch(items, solver, keep_timeseries, checks):
    """Run (key, params) items that share a batch key with the batched kernel; the outcomes are those
    :func:`run_variant` gives for each (``checks``: :func:`check_variants` of them). Never raises: where the
    batch cannot run, each variant runs alone."""
    from ..reference import simulate_batch
    from ..results import SimulationDiverged
    if solver != "reference" or any(checks[key][3] for key, _ in items):  # a streamed run goes alone
        return [run_variant(key, p, solver, keep_timeseries) for key, p in items]
    try:
        results = simulate_batch([p for _, p in items])
    except Exception:
        return [run_variant(key, p, solver, keep_timeseries) for key, p in items]
    outcomes = []
    for (key, p), r in zip(items, results):
        _, flags, warns, _ = checks[key]
        if isinstance(r, SimulationDiverged):
            r.result.extra.update(flags)
            result, status, error = r.result, "diverged", str(r)
        else:
            result, status, error = r, "ok", ""
            result.extra.update(flags)
        summary = result.summary()
        summary["status"], summary["message"] = status, error
        if warns:
            summary["warnings"] = list(warns)
        outcomes.append({"key": key, "status": status, "error": error, "summary": summary,
                         "timeseries": result.timeseries.data if keep_timeseries else None})
    return outcomes


def _run_batches(chunks, solver, keep_timeseries, checks, pool, finish_chunk, finish, died):
    """Each chunk with :func:`run_batch`, in ``pool`` (or here); a chunk whose worker dies runs again one
    variant at a time, each in a process of its own (``run_parallel``)."""
    from concurrent.futures import as_completed
    from concurrent.futures.process import BrokenProcessPool

    from .study import run_parallel
    if pool is None:
        for chunk in chunks:
            finish_chunk(run_batch(chunk, solver, keep_timeseries, {k: checks[k] for k, _ in chunk}))
        return
    futures = {pool.submit(_batch_worker, chunk, solver, keep_timeseries, {k: checks[k] for k, _ in chunk}): chunk
               for chunk in chunks}
    leftover = []
    for fut in as_completed(futures):
        try:
            outcomes = fut.result()
        except BrokenProcessPool:
            leftover += futures[fut]
            continue
        finish_chunk(outcomes)
    if leftover:
        run_parallel(_worker, [(key, p, solver, keep_timeseries) for key, p in leftover], 2, finish, died)


def _batch_worker(items, solver, keep_timeseries, checks):
    """Runs in the worker process: looks ``run_batch`` up there (picklable by name)."""
    return run_batch(items, solver, keep_timeseries, checks)


def _worker(key, params, solver, keep_timeseries):
    """Runs in the worker process: looks ``run_variant`` up there (picklable by name)."""
    return run_variant(key, params, solver, keep_timeseries)


#: Seconds to wait for a Dask scheduler before giving up with a message.
SCHEDULER_TIMEOUT = 5.0


def probe_scheduler(address):
    """Refuse a scheduler address that is malformed or where nothing accepts a TCP connection within
    ``SCHEDULER_TIMEOUT``; the full Dask handshake follows in :func:`_connect`."""
    import socket
    from urllib.parse import urlsplit
    if not isinstance(address, str) or not address.strip():
        raise ConfigError(f"--scheduler {address!r}: expected an address like tcp://host:8786")
    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if parts.scheme not in ("tcp", "tls") or not host or not port:
        raise ConfigError(f"--scheduler {address!r}: expected an address like tcp://host:8786 (scheme tcp or tls, "
                          f"a host and a port)")
    try:
        with socket.create_connection((host, port), timeout=SCHEDULER_TIMEOUT):
            pass
    except OSError as exc:
        raise ConfigError(f"--scheduler {address!r}: no Dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                          f"({exc.strerror or type(exc).__name__}); start one (dask scheduler) or use --dask-local N "
                          f"or the process pool (--jobs)") from None


def _connect(Client, address):
    """A client of the scheduler at ``address``, or a ConfigError naming it when it cannot be reached."""
    if not isinstance(address, str) or "://" not in address and ":" not in address:
        raise ConfigError(f"--scheduler {address!r}: expected an address like tcp://host:8786")
    try:
        return Client(address, timeout=f"{SCHEDULER_TIMEOUT:g}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ConfigError(f"--scheduler {address!r}: no Dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                          f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'timed out'}); start "
                          f"one (dask scheduler) or use --dask-local N or the process pool (--jobs)") from None


def sweep_summary(out_dir):
    """sweep.csv as a list of dicts."""
    with open(Path(out_dir) / "sweep.csv", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


__all__ = ["parse_param", "variants", "count_variants", "check_sweep_size", "variant_key", "run_variant", "run_sweep",
           "sweep_summary", "sweep_spec", "prepare_sweep_out", "csv_rows", "MAX_VARIANTS"]
