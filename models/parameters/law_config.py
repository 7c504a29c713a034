"""An adhesion law from its config value: ``track.adhesion`` (and ``adhesion_l``, ``adhesion_r``, a
patch's ``adhesion``), a law's name or an inline table of its coefficients, read and checked here.

Kept together and as it was (``make_adhesion_law``, ``_numbers`` and the key tables) while the law config
moves into the adhesion laws themselves (issue 19, item 1).
"""
from __future__ import annotations

import math

from ..adhesion import ADHESION_NAMES, EQ4_SETS, POLACH_SETS, Eq4Law, PolachLaw
from .errors import ConfigError
from .errors import unknown as _unknown

_EQ4_KEYS = ("a", "b_c", "d", "e", "f")
_POLACH_KEYS = ("mu0", "A", "B", "kA", "kS")
_POLACH_OPTIONAL = ("a", "b", "G", "c11")


def make_adhesion_law(spec, normal_force, key="track.adhesion"):
    """Adhesion law from a ``track.adhesion`` value (a name or an inline table); ``key`` names it in errors."""
    if isinstance(spec, str):
        if spec in EQ4_SETS:
            return EQ4_SETS[spec]
        if spec in POLACH_SETS:
            return PolachLaw(**POLACH_SETS[spec], Q=normal_force, name=spec)
        raise ConfigError(_unknown(key, spec, ADHESION_NAMES)
                          + ", or an inline table {a, b_c, d, e, f} or {mu0, A, B, kA, kS}")
    if isinstance(spec, dict):
        keys = set(spec)
        if keys == set(_EQ4_KEYS):
            values = _numbers(spec, _EQ4_KEYS, key)
            return Eq4Law(**values)
        if set(_POLACH_KEYS) <= keys <= set(_POLACH_KEYS) | set(_POLACH_OPTIONAL):
            values = _numbers(spec, tuple(keys), key)
            for k in ("mu0", "B", "a", "b", "G", "c11"):
                if k in values and not values[k] > 0:
                    raise ConfigError(f"{key}.{k} = {values[k]!r}: must be > 0")
            if not 0.0 <= values["A"] <= 1.0:
                raise ConfigError(f"{key}.A = {values['A']!r}: must be in [0, 1] (A = mu_inf/mu0)")
            if not 0.0 < values["kS"] <= values["kA"] <= 1.0:
                raise ConfigError(f"{key} kA = {values['kA']!r}, kS = {values['kS']!r}: Polach's "
                                  f"law needs 0 < kS <= kA <= 1")
            return PolachLaw(**values, Q=normal_force, name="polach-custom")
        raise ConfigError(f"{key} = {spec!r}: an inline table needs exactly the keys "
                          f"{{{', '.join(_EQ4_KEYS)}}} (Eq. 4) or {{{', '.join(_POLACH_KEYS)}}} plus optional "
                          f"{{{', '.join(_POLACH_OPTIONAL)}}} (Polach)")
    raise ConfigError(f"{key} = {spec!r}: must be one of {', '.join(ADHESION_NAMES)} or an inline table")


def _numbers(spec, keys, where="track.adhesion"):
    out = {}
    for key in keys:
        value = spec[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{where}.{key} = {value!r}: must be a finite number")
        out[key] = float(value)
    return out
