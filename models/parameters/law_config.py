"""An adhesion law from its config value: ``track.adhesion`` (and ``adhesion_l``, ``adhesion_r``, a
patch's ``adhesion``), a law's name or an inline table of its coefficients. Each law reads and checks its
own keys (``models/laws/``); the registry (``models.adhesion.make_law``) finds the law a value names."""
from __future__ import annotations

from ..adhesion import LawConfigError, make_law
from .errors import ConfigError


def make_adhesion_law(spec, normal_force, key="track.adhesion"):
    """Adhesion law from a ``track.adhesion`` value (a name or an inline table); ``key`` names it in errors."""
    try:
        return make_law(spec, normal_force, key)
    except LawConfigError as exc:
        raise ConfigError(str(exc)) from None
