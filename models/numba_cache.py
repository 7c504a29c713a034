"""The source stamp that keeps numba's disk cache of this package's kernels fresh.

numba stamps a cached function with the one file that defines it (numba issues #1833, #9483): a kernel in
``models/kernels.py`` is, however, compiled from functions of ``models/compiled.py``, ``models/contact.py``,
``models/adhesion.py``, ``electric/motor.py``, ``electric/foc.py`` and constants of ``models/results.py``, and
after an edit there numba would load the old machine code. But numba's cache index key includes the contents
of a function's closure cells (``numba/core/caching.py``, ``Cache._index_key``). So every function this
package caches on disk is made by a factory whose closure holds :func:`source_stamp`, a hash over every
source file compiled code can come from: any edit there compiles the function anew on its next use, through
numba's public ``cache=True`` alone. Every other compiled function of the package is not cached on disk; it
is compiled into the cached function that calls it (``models.compiled``).

The stamp covers every ``.py`` file of ``electric/`` and ``models/`` except the studies (``models/analysis``)
and the command line (``models/cli.py``), which feed no compiled code. Editing a comment in any other file
costs one compilation per kernel combination (about 4 s each), once.
"""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("electric", "models")
#: Files and folders under ``PACKAGES`` whose code never reaches a compiled function.
NOT_COMPILED = ("models/analysis", "models/cli.py")


def source_files() -> tuple[Path, ...]:
    """The source files the stamp covers, sorted."""
    files = (path for pkg in PACKAGES for path in (ROOT / pkg).rglob("*.py"))
    return tuple(sorted(path for path in files
                        if not any(path.relative_to(ROOT).as_posix().startswith(skip) for skip in NOT_COMPILED)))


@functools.lru_cache(maxsize=None)
def files_stamp() -> str:
    """A hash over the names and contents of :func:`source_files`, taken once per process (the code this
    process compiles is the code it imported)."""
    digest = hashlib.sha256()
    for path in source_files():
        digest.update(path.relative_to(ROOT).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def source_stamp() -> str:
    """The stamp a cached function's factory closes over: :func:`files_stamp` and the adhesion-law registry's
    identity (``models.adhesion.registry_stamp``: a law a user registers from their own file changes it)."""
    from .adhesion import registry_stamp  # adhesion imports the laws, which reach numba; this module stays light
    return files_stamp() + "+" + registry_stamp()


files_stamp()  # at import, next to the imports of the files it hashes
