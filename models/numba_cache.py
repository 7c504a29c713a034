"""numba's disk cache for this package's kernels, kept fresh when any source file they are built from changes.

numba stamps a cached kernel with the contents of the one file that defines it. A kernel in
``models/kernels.py`` is, however, compiled from functions in ``models/compiled.py``, ``models/contact.py``,
``models/adhesion.py``, ``electric/motor.py``, ``electric/foc.py`` and from constants in ``models/results.py``:
after an edit there, numba would load the old machine code and run the old equations, silently.

:func:`install` puts a cache locator in front of numba's own ones. For a function defined in this package it
keeps numba's choice of cache folder (``NUMBA_CACHE_DIR``, else the source's ``__pycache__``, else the user's
cache folder) and replaces the stamp by a hash over the defining file, the file that applies ``njit`` to it
(``compiled.py`` wraps functions of other files) and every package module these import, directly or through
others (read from the top-level ``import`` lines: compiled code sees only module globals). Any edit to one of
them recompiles the kernel once; an edit elsewhere (the command line, the studies) does not. Functions outside
the package, and a package whose files cannot be read, are left to numba's locators. Installed when
``models.compiled`` and ``models.kernels`` are imported, before their first ``@njit(cache=True)``.
"""
from __future__ import annotations

import functools
import hashlib
import os
import re
import sys
from pathlib import Path

from numba.core import caching

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("electric", "models")

# ``from X import a, b`` / ``from X import (a,\n b)`` / ``import X`` at a module's top level: compiled code sees
# only module globals (numba compiles no import statement), so imports inside functions do not count. The forms
# this does not read (an import indented in a top-level ``if``/``try``, a backslash continuation) are caught by
# tests/test_numba_cache.py, which compares this reading with Python's own parse of every package file.
_IMPORT = re.compile(r"^(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+(\([^)]*\)|[\w \t,]*)|import[ \t]+([\w., \t]+))",
                     re.MULTILINE)


def _module_file(name: str) -> Path | None:
    """The source file of package module ``name`` (``models.contact``), or None if it is not one."""
    if name.split(".")[0] not in PACKAGES:
        return None
    return _module_file_in(ROOT, name)


@functools.lru_cache(maxsize=None)
def _module_file_in(root: Path, name: str) -> Path | None:
    base = root.joinpath(*name.split("."))
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    path = base.with_suffix(".py")
    return path if path.is_file() else None


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> set[str]:
    """The package modules the source file ``path`` imports at its top level."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for match in _IMPORT.finditer(path.read_text(encoding="utf-8")):
        stem, names, plain = match.groups()
        if plain is not None:
            candidates = [part.strip().split(" ")[0] for part in plain.split(",")]
        else:
            if stem.startswith("."):
                level = len(stem) - len(stem.lstrip("."))
                base = package.split(".")[:len(package.split(".")) - (level - 1)]
                stem = ".".join(base + ([stem.lstrip(".")] if stem.lstrip(".") else []))
            # ``from pkg import module`` names that module; ``from module import thing`` the module itself
            names = names.strip("()")
            subs = [f"{stem}.{n.split()[0]}" for n in names.split(",") if n.strip()]
            modules = [sub for sub in subs if _module_file(sub) is not None]
            candidates = modules if modules and len(modules) == len(subs) else [stem] + modules
        for candidate in candidates:
            # a module, or the nearest package that holds it (``import models.x.y`` counts models.x.y)
            while candidate and _module_file(candidate) is None:
                candidate = candidate.rpartition(".")[0]
            if candidate:
                found.add(candidate)
    found.discard(name)
    return found


@functools.lru_cache(maxsize=None)
def source_files(path: Path) -> tuple[Path, ...]:
    """``path`` and the files of every package module it imports, directly or through others, sorted."""
    seen = {path}
    todo = [path]
    while todo:
        for module in imported_modules(todo.pop()):
            file = _module_file(module)
            if file not in seen:
                seen.add(file)
                todo.append(file)
    return tuple(sorted(seen))


@functools.lru_cache(maxsize=None)
def _file_hash(path: Path, mtime_ns: int, size: int) -> bytes:
    # keyed on (mtime, size) as numba's own stamp is, so a file edited while the process runs is hashed again
    return hashlib.sha256(path.read_bytes()).digest()


def source_stamp(files: tuple[Path, ...]) -> str:
    """A hash over the names and contents of ``files``."""
    digest = hashlib.sha256()
    for file in files:
        st = os.stat(file)
        digest.update(str(file.relative_to(ROOT)).encode())
        digest.update(_file_hash(file, st.st_mtime_ns, st.st_size))
    return digest.hexdigest()


class PackageSourceLocator(caching._CacheLocator):
    """numba's locator for a function of this package, with the stamp of :func:`source_stamp` over its
    :func:`source_files`."""

    # numba's locators as they stood before install(): the one that would have served the function
    numba_locators: tuple = ()

    def __init__(self, numba_locator, files):
        self._numba_locator = numba_locator
        self._files = files

    def ensure_cache_path(self):
        self._numba_locator.ensure_cache_path()

    def get_cache_path(self):
        return self._numba_locator.get_cache_path()

    def get_source_stamp(self):
        return source_stamp(self._files)

    def get_disambiguator(self):
        return self._numba_locator.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            path = Path(py_file).resolve()
            path.relative_to(ROOT)
        except (OSError, ValueError):
            return None
        if not path.is_file() or _module_file(_module_name(path)) != path:
            return None
        try:
            # the file that applies the decorator counts too: compiled.py wraps functions of contact.py, motor.py
            # and foc.py, and a change of its jit options there must recompile them
            # (reading them for their imports also proves them readable for the stamp)
            files = tuple(sorted(set(source_files(path)) | set(source_files(_decorating_file(path)))))
        except (OSError, UnicodeDecodeError, ValueError):  # an unreadable module: numba's own locators decide
            return None
        for locator_class in cls.numba_locators:
            locator = locator_class.from_function(py_func, py_file)
            if locator is not None:
                return cls(locator, files)
        return None


def _decorating_file(defining: Path) -> Path:
    """The package file whose code is applying ``njit`` now (the nearest package frame outside this module and
    numba), or ``defining`` if there is none."""
    frame = sys._getframe(1)
    while frame is not None:
        path = _package_file(frame.f_code.co_filename)
        if path is not None:
            return path
        frame = frame.f_back
    return defining


@functools.lru_cache(maxsize=None)
def _package_file(filename: str) -> Path | None:
    """The resolved path of ``filename`` if it is a package module other than this one, else None."""
    if not filename.endswith(".py"):
        return None
    path = Path(filename).resolve()
    if path == Path(__file__).resolve() or not path.is_relative_to(ROOT):
        return None
    return path if _module_file(_module_name(path)) == path else None


def install():
    """Put :class:`PackageSourceLocator` first in numba's cache locators (once)."""
    classes = caching.CacheImpl._locator_classes
    if PackageSourceLocator not in classes:
        PackageSourceLocator.numba_locators = tuple(classes)
        classes.insert(0, PackageSourceLocator)
