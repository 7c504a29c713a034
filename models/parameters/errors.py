"""The errors of a refused parameter, and the nearest-valid-name hint their messages carry."""
from __future__ import annotations

import difflib


class ConfigError(ValueError):
    """A parameter, config key or value that is not allowed. The message names it, its value and what
    is allowed."""


class ConfigTypeError(ConfigError, TypeError):
    """A parameter or argument of the wrong type (``Drivetrain(k2=True)``, ``load_config(3)``): both a
    :class:`ConfigError` and a ``TypeError``; the message names it, its value and the allowed types."""


def unknown(kind, name, allowed):
    """"unknown {kind} {name!r}; did you mean …? Allowed: …" with the nearest allowed name."""
    near = difflib.get_close_matches(str(name), list(allowed), n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return f"unknown {kind} {name!r}{hint} Allowed: {', '.join(allowed)}"
