"""A sweep's variants on a Dask cluster (``wheelset-drive sweep --scheduler ADDRESS`` or ``--dask-local N``).

The tasks are cut once the client is connected, from the threads the cluster has (``Client.nthreads``): a
variant that the batched kernel can take runs in a chunk of variants of its batch key (``sweep.run_batch``), of
:func:`chunk_size` variants, so that every thread gets at least ``TASKS_PER_THREAD`` tasks; with up to
``TASKS_PER_THREAD`` variants per thread each variant is a task of its own. Every other variant is one task
(``sweep.run_variant``). The results arrive as each task finishes (``as_completed``) and are saved at once, so
progress is reported per variant (per chunk on sweeps of more than ``TASKS_PER_THREAD`` variants per thread),
and a killed client loses no finished task. A task of a worker that dies runs again on another worker (Dask's
own rescheduling). A chunk gives the numbers its variants give one at a time: each variant is its own kernel
call (``models.reference.simulate_batch``), so the results are those of the process pool (``--jobs``).
"""
from __future__ import annotations

from ..parameters import ConfigError

#: Tasks per cluster thread at least, while the chunks are not below one variant: many more than one, so a
#: thread that finishes early takes more work and progress arrives often.
TASKS_PER_THREAD = 16


def chunk_size(n_items, threads, most):
    """Variants per task for ``n_items`` variants of one batch key on a cluster of ``threads`` threads: at least
    ``TASKS_PER_THREAD`` tasks per thread, one variant at least, ``most`` at most."""
    return max(1, min(most, n_items // (TASKS_PER_THREAD * max(1, threads))))


def cluster_threads(client):
    """The threads of the cluster's workers now (``Client.nthreads``), at least 1 (a cluster whose workers have
    not joined yet runs the tasks when they do)."""
    return max(1, sum(client.nthreads().values()))


def dask_task(items, solver, keep_timeseries, checks, run_batch, run_variant):
    """Runs on a worker: (the worker's address, the outcomes of ``items``): with ``checks`` the batched run of
    one batch key (``run_batch``, ``sweep.run_batch``), without them each variant alone (``run_variant``,
    ``sweep.run_variant``; both passed in, by name, as ``sweep`` imports this module)."""
    from distributed import get_worker

    if checks is None:
        outcomes = [run_variant(key, p, solver, keep_timeseries) for key, p in items]
    else:
        outcomes = run_batch(items, solver, keep_timeseries, checks)
    return get_worker().address, outcomes


def _local_cluster(LocalCluster, n_workers):
    """A local cluster of ``n_workers`` processes that ignore SIGINT, as the process pool's workers do: a
    terminal's Ctrl-C goes to the whole process group, and each worker printed a KeyboardInterrupt traceback
    while this process, which owns the cluster, was already ending it. The workers inherit SIGINT ignored
    from the moment they are started (a Ctrl-C in those few seconds is not seen); a worker the cluster
    restarts later (after a crash) has Python's default handler again.

    The workers also log at level critical only (Dask's configuration from the environment,
    ``DASK_LOGGING__DISTRIBUTED``, read as they start): after a Ctrl-C, each logged "Failed to communicate
    with scheduler during heartbeat" with a traceback while the cluster was being closed. A variant's own
    failure reaches this process as its result (``sweep.run_variant`` never raises), and the scheduler's
    messages, in this process, are kept."""
    import os
    import signal
    import threading
    held = None
    if threading.current_thread() is threading.main_thread():
        held = signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging = os.environ.get(WORKER_LOGGING)
    os.environ[WORKER_LOGGING] = "critical"
    try:
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)
    finally:
        if held is not None:
            signal.signal(signal.SIGINT, held)
        if logging is None:
            os.environ.pop(WORKER_LOGGING, None)
        else:
            os.environ[WORKER_LOGGING] = logging


#: The environment variable of Dask's ``logging.distributed`` setting, which the local workers read as they start.
WORKER_LOGGING = "DASK_LOGGING__DISTRIBUTED"


def run_dask(todo, solver, keep_timeseries, scheduler, dask_local, finish_chunk, groups, checks, most, connect,
             runners):
    """Run ``todo`` ((key, params) pairs) on Dask: the variants of ``groups`` (lists of (key, params) of one
    batch key) in chunks of :func:`chunk_size`, the others one task each; ``finish_chunk(outcomes)`` in this
    process as each task finishes. ``connect(Client, address)`` makes the client of ``scheduler``; else a local
    cluster of ``dask_local`` worker processes of one thread each. ``runners``: (``sweep.run_batch``,
    ``sweep.run_variant``). Returns the addresses of the workers that ran a task."""
    try:
        from dask.distributed import Client, LocalCluster
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise ConfigError("Dask is not installed: pip install 'wheelset-drive[dask]'") from None
    cluster = None
    used = set()
    try:
        if scheduler:
            client = connect(Client, scheduler)
        else:
            cluster = _local_cluster(LocalCluster, dask_local)
            client = Client(cluster)
        with client:
            threads = cluster_threads(client)
            tasks = []
            for items in groups:
                size = chunk_size(len(items), threads, most)
                tasks += [(items[i:i + size], {k: checks[k] for k, _ in items[i:i + size]})
                          for i in range(0, len(items), size)]
            grouped = {key for items in groups for key, _ in items}
            tasks += [([(key, p)], None) for key, p in todo if key not in grouped]
            futures = [client.submit(dask_task, items, solver, keep_timeseries, chunk_checks, *runners, pure=False,
                                     key=f"{'batch' if chunk_checks else 'variant'}-{items[0][0]}-{len(items)}")
                       for items, chunk_checks in tasks]
            for fut in dask_completed(futures):
                address, outcomes = fut.result()
                used.add(address)
                finish_chunk(outcomes)
    finally:
        if cluster is not None:
            cluster.close()
    return used
