"""The registry of the wheel–rail adhesion laws μ(s, w), and the front every dispatcher asks.

A law is one module of ``models/laws/`` (``eq4.py``: the paper's Eq. (4) with Table 1; ``polach.py``:
Polach's creep-force law) that owns its μ, ∂μ, symbolic form for Exudyn, config keys, named sets and
checks, its number of coefficients and whether it depends on the slip velocity (``models.laws.base``).
Every law has the same interface, ``law.mu(s, w)``, with the longitudinal creep ``s = (r·ω − V)/V`` [–]
and the slip velocity ``w = r·ω − V`` [m/s]; every law is odd in ``s``: ``μ(−s, −w) = −μ(s, w)``
(MODEL-NOTES, Equations 7).

This module lists the laws (:data:`LAWS`, one line per law of the package: a law's ``kind`` is its place
there) and builds from them what the others dispatch on: :func:`law_mu` and :func:`law_dmu` (the Python
path: Exudyn's Python user functions, the stability model's Jacobian), :func:`make_law` (the config),
:data:`N_COEFFS` (the width of the compiled coefficient tables); ``models.compiled`` builds the compiled
dispatch and the Exudyn builder the symbolic one from :func:`laws`. Nothing outside ``models/laws/`` names
a law.

A user adds a law without touching the package: subclass ``models.laws.base.AdhesionLaw`` and call
:func:`register`. Its ``kind`` is then drawn from the hash of its code (:func:`registry_stamp`), so that
compiled code cached under a kind always holds that law's code.

Adding a law to the package: a module in ``models/laws/`` and its class in :data:`LAWS`.
"""
from __future__ import annotations

import hashlib
import inspect
from pathlib import Path

from .laws.base import AdhesionLaw, LawConfigError, finite_numbers, unknown_name
from .laws.eq4 import EQ4_DRY, EQ4_WET, Eq4Law
from .laws.polach import POLACH_SETS, PolachLaw

#: The package's laws, one line each; a law's ``kind`` is its index here.
LAWS = (
    Eq4Law,
    PolachLaw,
)
for _kind, _law in enumerate(LAWS):
    _law.kind = _kind
KIND_EQ4 = Eq4Law.kind
KIND_POLACH = PolachLaw.kind

#: The width of the compiled coefficient tables: the most coefficients a law of the package has. A law
#: registered at run time may have as many, not more.
N_COEFFS = max(law.N_COEFFS for law in LAWS)

#: Kinds of laws registered at run time start here (below: the package's laws, by index).
REGISTERED_KIND_BASE = 1 << 20

EQ4_SETS = Eq4Law.SETS
ADHESION_NAMES = tuple(name for law in LAWS for name in law.SETS)  # the package's named sets

_registered = {}     # NAME -> law class registered at run time
_by_kind = {law.kind: law for law in LAWS}
_listeners = []
_stamp = None


# the formulas under their earlier names
polach_mu = PolachLaw.scalar_mu
polach_dmu = PolachLaw.scalar_dmu


def eq4_mu(s, c):
    """μ(s) of Eq. (4) with ``c = (a, b_c, d, e, f)`` (``Eq4Law.scalar_mu``)."""
    return Eq4Law.scalar_mu(s, 0.0, c)


def eq4_dmu(s, c):
    """dμ/ds of Eq. (4) (``Eq4Law.scalar_dmu``)."""
    return Eq4Law.scalar_dmu(s, 0.0, c)[0]


def laws() -> tuple:
    """Every law class, the package's then the registered ones, each with its ``kind``."""
    return LAWS + tuple(_registered.values())


def registered_laws() -> tuple:
    """The laws registered at run time (:func:`register`), not part of the package."""
    return tuple(_registered.values())


def law_of_kind(kind: int):
    """The law class of ``kind``."""
    return _by_kind[kind]


def law_mu(kind, s, w, c):
    """μ(s, w) of the law ``kind`` with coefficients ``c``."""
    return _by_kind[kind].scalar_mu(s, w, c)


def law_dmu(kind, s, w, c):
    """(∂μ/∂s, ∂μ/∂w) of the law ``kind`` with coefficients ``c`` (∂μ/∂w = 0 for a law of s alone)."""
    return _by_kind[kind].scalar_dmu(s, w, c)


def set_names() -> tuple:
    """The named parameter sets of every law ("dry", "wet", "polach-dry", ...), as configs give them."""
    return tuple(name for law in laws() for name in law.SETS)


def make_law(spec, normal_force, key="track.adhesion"):
    """The law of a ``track.adhesion`` value: a set's name or an inline table, on a wheel of load
    ``normal_force`` [N]; raises :class:`LawConfigError` naming ``key``, the value and what is allowed."""
    candidates = laws()
    if isinstance(spec, str):
        for law in candidates:
            if spec in law.SETS:
                return law.from_set(spec, normal_force)
        raise LawConfigError(unknown_name(key, spec, set_names()) + ", or an inline table "
                             + " or ".join(law.table_form() for law in candidates))
    if isinstance(spec, dict):
        for law in candidates:
            if law.accepts_table(spec):
                keys = [k for k in law.TABLE_KEYS + law.TABLE_OPTIONAL if k in spec]
                return law.from_table(finite_numbers(spec, keys, key), normal_force, key)
        raise LawConfigError(f"{key} = {spec!r}: an inline table needs exactly the keys "
                             + " or ".join(law.table_form(long=True) for law in candidates))
    raise LawConfigError(f"{key} = {spec!r}: must be one of {', '.join(set_names())} or an inline table")


def register(law):
    """Add the law class ``law`` (a subclass of ``models.laws.base.AdhesionLaw``) to the registry, so that
    configs may name its sets and tables and every solver and the stability model run it; returns it (so
    it can decorate the class). A law registered again under the same ``NAME`` replaces the earlier one.
    Register before the first run that uses it: a kernel compiled earlier in the process for patches, a
    vehicle or the table fallback does not know the law (its creep torque is NaN, the run stops)."""
    if not (isinstance(law, type) and issubclass(law, AdhesionLaw)):
        raise TypeError(f"register({law!r}): a law is a subclass of models.laws.base.AdhesionLaw")
    if not law.NAME or any(law.NAME == known.NAME for known in LAWS):
        raise ValueError(f"register({law.__name__}): NAME = {law.NAME!r} must be a new name; taken: "
                         f"{', '.join(known.NAME for known in LAWS)}")
    if not 1 <= law.N_COEFFS <= N_COEFFS:
        raise ValueError(f"register({law.__name__}): N_COEFFS = {law.N_COEFFS}: the compiled tables hold 1 to "
                         f"{N_COEFFS} coefficients; a law with more goes into the package (models/adhesion.py: LAWS)")
    for attribute in ("scalar_mu", "scalar_dmu", "symbolic"):
        if not callable(getattr(law, attribute)):
            raise ValueError(f"register({law.__name__}): {attribute} must be a function (s, w, c)")
    others = [name for known in laws() if known.NAME != law.NAME for name in known.SETS]
    clash = [name for name in law.SETS if name in others]
    if clash:
        raise ValueError(f"register({law.__name__}): the set name {clash[0]!r} is another law's")
    unregister(law.NAME)
    law.kind = REGISTERED_KIND_BASE + int(_code_hash(law)[:10], 16)
    _registered[law.NAME] = law
    _by_kind[law.kind] = law
    _changed()
    return law


def unregister(law) -> None:
    """Remove a law registered with :func:`register` (its class or ``NAME``); nothing if it is not there."""
    name = law if isinstance(law, str) else law.NAME
    old = _registered.pop(name, None)
    if old is not None:
        del _by_kind[old.kind]
        _changed()


def on_change(listener) -> None:
    """Call ``listener()`` whenever a law is registered or removed (``models.compiled`` rebuilds its
    dispatch)."""
    _listeners.append(listener)


def registry_stamp() -> str:
    """A hash identifying the registered laws: each law's name, kind, width and the source of its μ and ∂μ
    (the whole file that defines them). Part of the key under which compiled kernels may be cached."""
    global _stamp
    if _stamp is None:
        digest = hashlib.sha256()
        for law in laws():
            digest.update(f"{law.NAME}:{law.kind}:".encode())
            digest.update(_code_hash(law).encode())
        _stamp = digest.hexdigest()
    return _stamp


def _changed():
    global _stamp
    _stamp = None
    for listener in _listeners:
        listener()


def _code_hash(law) -> str:
    """A hash of the law's width, its slip-velocity flag and the code of its μ and ∂μ: the source files
    that define them (helpers beside them count), else their source, else their byte code."""
    digest = hashlib.sha256(f"{law.NAME}:{law.N_COEFFS}:{law.USES_SLIP_VELOCITY}".encode())
    for text in dict.fromkeys(_source(f) for f in (law.scalar_mu, law.scalar_dmu)):
        digest.update(text)
    return digest.hexdigest()


def _source(function) -> bytes:
    try:
        return Path(inspect.getsourcefile(function)).read_bytes()
    except (TypeError, OSError):
        pass
    try:
        return inspect.getsource(function).encode()
    except (TypeError, OSError):
        code = function.__code__
        return code.co_code + repr((code.co_consts, code.co_names)).encode()


__all__ = ["AdhesionLaw", "LawConfigError", "LAWS", "N_COEFFS", "KIND_EQ4", "KIND_POLACH", "Eq4Law", "PolachLaw",
           "EQ4_DRY", "EQ4_WET", "EQ4_SETS", "POLACH_SETS", "ADHESION_NAMES", "eq4_mu", "eq4_dmu", "polach_mu",
           "polach_dmu", "laws", "registered_laws", "law_of_kind", "law_mu", "law_dmu", "set_names", "make_law",
           "register", "unregister", "on_change", "registry_stamp"]
