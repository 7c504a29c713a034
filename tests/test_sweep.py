"""The sweep command: variants, resumability, failures, bad input, and Dask."""
import csv
import json
from pathlib import Path

import pytest

from models import ConfigError, DriveParameters, simulate
from models.analysis import sweep as sw
from models.cli import main

BASE = Path(__file__).resolve().parents[1] / "runs" / "base.toml"
SHORT = DriveParameters().replace(simulation=dict(t_end=0.05))


def rows(out):
    with open(Path(out) / "sweep.csv") as fh:
        return list(csv.DictReader(fh))


def test_param_forms():
    assert sw.parse_param("k2=1e7,2e7") == ([("drivetrain", "k2")], [1e7, 2e7])
    assert sw.parse_param("drivetrain.c2=50:200:4") == ([("drivetrain", "c2")], [50.0, 100.0, 150.0, 200.0])
    assert sw.parse_param("k2+k3=1e7") == ([("drivetrain", "k2"), ("drivetrain", "k3")], [1e7])
    assert sw.parse_param("adhesion=dry,wet") == ([("track", "adhesion")], ["dry", "wet"])


@pytest.mark.parametrize("specs, words", [
    (["k_2=1e7"], "did you mean 'k2'"),
    (["drivetrain.kk2=1e7"], "did you mean drivetrain.k2"),
    (["c2=50:200"], "start:stop:n"),
    (["c2=50:200:x"], "start:stop:n"),
    (["c2="], "no values"),
    ([], "empty sweep"),
    (["k2=-1e7"], "drivetrain.k2 = -10000000.0"),
    (["k2=1e7", "drivetrain.k2=2e7"], "swept twice"),
])
def test_bad_sweeps_are_refused_before_any_run(specs, words):
    with pytest.raises(ConfigError, match=words.replace("(", r"\(").replace(".", r"\.")):
        sw.variants(SHORT, specs)


def test_cli_bad_param_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["sweep", str(BASE), "--param", "c2=1:2", "--out", str(out), "--quiet"]) == 2
    assert "start:stop:n" in capsys.readouterr().err
    assert not out.exists()


def test_sweep_rows_equal_single_runs_and_rerun_skips(tmp_path):
    out = tmp_path / "s"
    table, counts = sw.run_sweep(SHORT, ["k2+k3=1e7,2e7", "c2=50,150"], out, "reference", jobs=2, progress=False,
                                 keep_timeseries=True)
    assert counts == {"run": 4, "skipped": 0, "failed": 0, "variants": 4}
    got = rows(out)
    assert [r["drivetrain.k2"] for r in got] == ["10000000.0", "10000000.0", "20000000.0", "20000000.0"]
    assert [r["drivetrain.c2"] for r in got] == ["50.0", "150.0", "50.0", "150.0"]
    direct = simulate(SHORT.replace(drivetrain=dict(k2=2e7, k3=2e7, c2=150.0)), "reference", progress=False)
    assert float(got[3]["E_el_kWs"]) == pytest.approx(direct.E_el / 1e3, rel=1e-12)
    assert (out / "variants" / got[3]["key"] / "timeseries.csv").exists()
    _, again = sw.run_sweep(SHORT, ["k2+k3=1e7,2e7", "c2=50,150"], out, "reference", jobs=2, progress=False)
    assert again["run"] == 0 and again["skipped"] == 4


def test_interrupted_sweep_keeps_finished_variants(tmp_path, monkeypatch):
    out = tmp_path / "s"
    real = sw.run_variant
    calls = []

    def interrupted(key, params, solver, keep):
        calls.append(key)
        if len(calls) == 3:
            raise KeyboardInterrupt  # Ctrl-C during the third variant
        return real(key, params, solver, keep)

    monkeypatch.setattr(sw, "run_variant", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(SHORT, ["c2=10,20,30,40"], out, "reference", jobs=1, progress=False, batch=False)
    monkeypatch.setattr(sw, "run_variant", real)
    done = [p for p in (out / "variants").iterdir() if (p / "summary.json").exists()]
    assert len(done) == 2
    _, counts = sw.run_sweep(SHORT, ["c2=10,20,30,40"], out, "reference", jobs=1, progress=False)
    assert counts["skipped"] == 2 and counts["run"] == 2
    assert all(r["status"] == "ok" for r in rows(out))


def test_failed_variant_is_recorded_and_the_sweep_goes_on(tmp_path, capsys):
    out = tmp_path / "s"
    # the implicit solver cannot pass the dry law's jump in the direct-on-line start (currents "zero");
    # from the magnetised start it runs (an h outside RK4's region is now refused before any run:
    # tests/test_hardening_physics.py)
    code = main(["sweep", str(BASE), "--set", "simulation.t_end=0.05", "--param", "currents=steady-state,zero",
                 "--solver", "exudyn-implicit", "--out", str(out), "--quiet", "--jobs", "1"])
    assert code == 1
    got = rows(out)
    assert [r["status"] for r in got] == ["ok", "diverged"]
    assert "run diverged" in got[1]["error"]
    summary = json.loads((out / "variants" / got[1]["key"] / "summary.json").read_text())
    assert summary["status"] == "diverged"


def test_dask_local_cluster_gives_the_process_pool_results(tmp_path):
    pytest.importorskip("dask.distributed")
    specs = ["k2+k3=1e7,6.9e7", "c2+c3=50,200"]
    sw.run_sweep(SHORT, specs, tmp_path / "pool", "reference", jobs=2, progress=False)
    _, counts = sw.run_sweep(SHORT, specs, tmp_path / "dask", "reference", dask_local=2, progress=False)
    assert counts["run"] == 4 and counts["failed"] == 0
    a, b = rows(tmp_path / "pool"), rows(tmp_path / "dask")
    for ra, rb in zip(a, b):
        assert ra["key"] == rb["key"]
        for col in ("E_el_kWs", "P_el_kW", "twist_amplitude_rad", "twist_frequency_Hz"):
            assert ra[col] == rb[col]


def test_a_dask_cluster_of_4_workers_runs_tasks_on_all_4_with_the_pool_results(tmp_path):
    """Issue 24: 36 variants were cut into 2 tasks whatever the cluster; now every worker gets work, and the
    numbers are those of the process pool (--jobs 2), bit for bit."""
    pytest.importorskip("dask.distributed")
    from models.analysis.sweep_dask import TASKS_PER_THREAD, chunk_size
    assert chunk_size(36, 4, sw.BATCH_SIZE) == 1  # 36 variants: 36 tasks, not 2
    assert -(-1000 // chunk_size(1000, 4, sw.BATCH_SIZE)) >= TASKS_PER_THREAD * 4
    specs = ["k2+k3=1e7,2e7,4e7,6.9e7", "c2+c3=50,100,200,400"]
    sw.run_sweep(SHORT, specs, tmp_path / "pool", "reference", jobs=2, progress=False)
    _, counts = sw.run_sweep(SHORT, specs, tmp_path / "dask", "reference", dask_local=4, progress=False)
    assert counts["run"] == 16 and counts["failed"] == 0
    assert counts["dask_workers"] == 4
    assert (tmp_path / "dask" / "sweep.png").stat().st_size > 10_000  # the figures of merit, drawn at the end
    a, b = rows(tmp_path / "pool"), rows(tmp_path / "dask")
    for r in a + b:
        r.pop("wall_time_s")
    assert a == b


def test_dask_options_are_checked(tmp_path, capsys):
    assert main(["sweep", str(BASE), "--param", "c2=50", "--scheduler", "tcp://127.0.0.1:1",
                 "--dask-local", "2", "--out", str(tmp_path / "x")]) == 2
    assert "exclude each other" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["sweep", str(BASE), "--param", "c2=50", "--dask-local", "0"])


def test_a_dying_worker_is_recorded_and_the_others_finish(tmp_path, monkeypatch):
    """A worker process killed while it runs one variant: that variant is recorded as failed, the
    sweep rebuilds the pool and finishes the rest (fork start method: the patch reaches the workers)."""
    import multiprocessing
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("needs the fork start method")
    real = sw.run_variant

    def dying(key, params, solver, keep):
        if params.drivetrain.c2 == 30.0:
            import os
            os._exit(3)
        return real(key, params, solver, keep)

    monkeypatch.setattr(sw, "run_variant", dying)
    _, counts = sw.run_sweep(SHORT, ["c2=10,20,30,40"], tmp_path / "s", "reference", jobs=2, progress=False,
                             batch=False)
    got = {r["drivetrain.c2"]: r for r in rows(tmp_path / "s")}
    assert got["30.0"]["status"] == "failed" and "worker process died" in got["30.0"]["error"]
    assert all(got[c]["status"] == "ok" for c in ("10.0", "20.0", "40.0"))
    assert counts["failed"] == 1


def test_a_batched_sweep_too_small_for_a_pool_runs_in_this_process(tmp_path, monkeypatch):
    """Below POOL_MIN_WORK the batched chunks run here (forking costs more than the work); above, in a pool."""
    pools = []
    real = sw._fork_pool
    monkeypatch.setattr(sw, "_fork_pool", lambda jobs: pools.append(jobs) or real(jobs))
    sw.run_sweep(SHORT, ["c2=10,20"], tmp_path / "small", "reference", jobs=2, progress=False)
    assert pools == []
    # the estimate by hand: two variants' checks and steps against the threshold
    from models.results import run_steps
    steps = run_steps(SHORT)[0]
    assert 2 * (sw.CHECK_TIME + sw.STEP_TIME * steps) < sw.POOL_MIN_WORK
    monkeypatch.setattr(sw, "POOL_MIN_WORK", 0.0)
    sw.run_sweep(SHORT, ["c2=10,20"], tmp_path / "pooled", "reference", jobs=2, progress=False)
    assert pools == [2]
    small, pooled = rows(tmp_path / "small"), rows(tmp_path / "pooled")
    for r in small + pooled:
        r.pop("wall_time_s")
    assert small == pooled


def test_the_batched_sweep_gives_the_one_at_a_time_results(tmp_path):
    specs = ["k2+k3=1e7,6.9e7", "c2+c3=0,50,200", "adhesion=dry,polach-dry"]
    sw.run_sweep(SHORT, specs, tmp_path / "one", "reference", jobs=1, progress=False, batch=False)
    for jobs in (1, 2):
        _, counts = sw.run_sweep(SHORT, specs, tmp_path / f"b{jobs}", "reference", jobs=jobs, progress=False)
        assert counts["run"] == 12 and counts["failed"] == 0
        for ra, rb in zip(rows(tmp_path / "one"), rows(tmp_path / f"b{jobs}")):
            assert ra["key"] == rb["key"]
            for col in sw.SUMMARY_COLUMNS:
                if col != "wall_time_s":
                    assert ra[col] == rb[col], col
        for key in (r["key"] for r in rows(tmp_path / "one")):
            a = json.loads((tmp_path / "one" / "variants" / key / "summary.json").read_text())
            b = json.loads((tmp_path / f"b{jobs}" / "variants" / key / "summary.json").read_text())
            a.pop("wall_time_s"), b.pop("wall_time_s")
            assert a == b


def test_a_dying_worker_in_a_batch_is_isolated(tmp_path, monkeypatch):
    import multiprocessing
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("needs the fork start method")
    real_batch, real = sw.run_batch, sw.run_variant

    def dying_batch(items, *args):
        if any(p.drivetrain.c2 == 30.0 for _, p in items):
            import os
            os._exit(3)
        return real_batch(items, *args)

    def dying(key, params, solver, keep):
        if params.drivetrain.c2 == 30.0:
            import os
            os._exit(3)
        return real(key, params, solver, keep)

    monkeypatch.setattr(sw, "run_batch", dying_batch)
    monkeypatch.setattr(sw, "run_variant", dying)
    monkeypatch.setattr(sw, "POOL_MIN_WORK", 0.0)  # this sweep is small enough to run in-process otherwise
    _, counts = sw.run_sweep(SHORT, ["c2=10,20,30,40,50,60"], tmp_path / "s", "reference", jobs=2, progress=False)
    got = {r["drivetrain.c2"]: r for r in rows(tmp_path / "s")}
    assert got["30.0"]["status"] == "failed" and "worker process died" in got["30.0"]["error"]
    assert counts["failed"] == 1 and sum(r["status"] == "ok" for r in got.values()) == 5
