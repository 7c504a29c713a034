"""The errors of a refused parameter, and the nearest-valid-name hint their messages carry."""
from __future__ import annotations

import difflib
import re

LONGEST_SHOWN = 200  # characters of one value a message shows whole; a longer one by its start and its length
_LONG_RUN = re.compile(r"\S{%d,}" % (LONGEST_SHOWN + 1))


def shorten_long_values(message: str) -> str:
    """``message`` with every run of more than :data:`LONGEST_SHOWN` non-blank characters (a pasted value,
    a 1-MB string) cut to its first 60 and its length, so that an error stays readable."""
    return _LONG_RUN.sub(lambda m: f"{m.group()[:60]}…({len(m.group())} characters)", message)


class ConfigError(ValueError):
    """A parameter, config key or value that is not allowed. The message names it, its value and what
    is allowed (a value longer than :data:`LONGEST_SHOWN` characters by its start and its length)."""

    def __init__(self, message="", *args):
        super().__init__(shorten_long_values(str(message)), *args)


class ConfigTypeError(ConfigError, TypeError):
    """A parameter or argument of the wrong type (``Drivetrain(k2=True)``, ``load_config(3)``): both a
    :class:`ConfigError` and a ``TypeError``; the message names it, its value and the allowed types."""


def unknown(kind, name, allowed):
    """"unknown {kind} {name!r}; did you mean …? Allowed: …" with the nearest allowed name."""
    near = difflib.get_close_matches(str(name), list(allowed), n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return f"unknown {kind} {name!r}{hint} Allowed: {', '.join(allowed)}"


def check_flag(where: str, name: str, value) -> None:
    """Refuse a flag argument that is not a bool (``allow_large='no'`` would otherwise read as true)."""
    if not isinstance(value, bool):
        raise ConfigTypeError(f"{where}({name}={value!r:.60}): must be True or False (not a {type(value).__name__})")
