"""A line on stderr before numba compiles a kernel, so that a first use is not a silent wait.

Whether numba's disk cache holds a kernel cannot be asked before the call through numba's public interface,
so this package notes it itself: after a kernel's first call in a process returns, a marker file named by a
hash of the kernel's combination, the source stamp (``models.numba_cache.source_stamp``), numba's and
Python's versions is written next to numba's cache (``NUMBA_CACHE_DIR`` if set, else ``models/__pycache__``,
where numba caches ``models/kernels.py``, or where that is not writable ``~/.cache/wheelset-drive``). No marker: the call compiles, and the line says so before it
starts. A marker but a call still busy after ``SLOW_LOAD`` seconds (numba's cache cleared, or a loaded
machine): a line says that at that time. Either way the line after the call gives the time taken.
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import sys
import threading
import time
from pathlib import Path

#: A kernel combination's first compilation on an idle 2-core machine [s]: 8.9-12.2 s for the four cases of
#: ``benchmarks/bench_compile.py`` (README, "Speed"); under a load average of 15 on 2 cores the same cases
#: took 69-192 s. From the cache: 0.46-0.54 s idle, 2.3-6.8 s under that load.
TYPICAL_COMPILE_S = 10
#: A call from the cache still busy after this is reported [s].
SLOW_LOAD = 3.0

_LOADED = set()  # the kernels (numba dispatchers) this process has called already


def _marker(key):
    """The marker file of ``key`` (a string naming the kernel's combination), or None without a cache folder."""
    import numba

    from .numba_cache import source_stamp
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if not folder:
        here = Path(__file__).resolve().parent
        folder = here / "__pycache__"
        if not os.access(folder if folder.exists() else here, os.W_OK):  # an installed, read-only package
            folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "wheelset-drive"
    digest = hashlib.sha256("\0".join((key, source_stamp(), numba.__version__, sys.version)).encode()).hexdigest()
    return Path(folder) / "wheelset-drive-compiled" / digest[:24]


@contextlib.contextmanager
def compile_notice(run, describe, label, enabled=True, stream=None):
    """Around the first call in this process of the kernel ``run`` (``describe()`` names its combination): a
    line on ``stream`` (stderr) before it if numba is about to compile it, or once it has taken ``SLOW_LOAD``
    seconds; a line with the time taken after it. Silent with ``enabled`` False, and for a kernel called
    already."""
    if run in _LOADED:
        yield
        return
    stream = stream or sys.stderr
    marker = _marker(describe())
    said = []

    def say(text):
        if enabled:
            stream.write(text + "\n")
            stream.flush()
            said.append(text)

    if not marker.exists():
        say(f"{label}: compiling (first use of this combination, about {TYPICAL_COMPILE_S} s on an idle machine, "
            f"longer under load; numba caches it for the next runs)")
    timer = threading.Timer(SLOW_LOAD, lambda: said or say(f"{label}: loading the compiled kernel takes longer than "
                                                           f"{SLOW_LOAD:g} s (a loaded machine, or numba compiling "
                                                           f"it anew)"))
    timer.daemon = True
    t0 = time.perf_counter()
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
    _LOADED.add(run)
    if said:
        say(f"{label}: kernel ready after {time.perf_counter() - t0:.1f} s")
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.touch()
    except OSError:  # a read-only cache folder: the next run says "compiling" again, or reports a slow load
        pass
