"""Parameter names and value ranges as the commands take them (``--param``, ``--map``): one parser for
the sweep and the stability map."""
from __future__ import annotations

import difflib
import math

import numpy as np

from ..parameters import SECTIONS, ConfigError, section_keys


def resolve_name(name):
    """``k2`` or ``drivetrain.k2`` → ("drivetrain", "k2"); a bare key must be unique across sections."""
    name = name.strip()
    if "." in name:
        section, key = name.split(".", 1)
        if section not in SECTIONS:
            near = difflib.get_close_matches(section, list(SECTIONS), n=1)
            raise ConfigError(f"--param {name!r}: unknown section {section!r}"
                              + (f"; did you mean {near[0]!r}?" if near else "") + f" Allowed: {', '.join(SECTIONS)}")
        if key not in section_keys(SECTIONS[section]):
            near = difflib.get_close_matches(key, section_keys(SECTIONS[section]), n=1)
            raise ConfigError(f"--param {name!r}: unknown parameter {key!r} in [{section}]"
                              + (f"; did you mean {section}.{near[0]}?" if near else ""))
        return section, key
    hits = [(s, name) for s, cls in SECTIONS.items() if name in section_keys(cls)]
    if len(hits) == 1:
        return hits[0]
    if len(hits) > 1:
        raise ConfigError(f"--param {name!r} is ambiguous: write one of " + ", ".join(f"{s}.{k}" for s, k in hits))
    every = [k for cls in SECTIONS.values() for k in section_keys(cls)]
    near = difflib.get_close_matches(name, every, n=1)
    raise ConfigError(f"--param {name!r}: no such parameter" + (f"; did you mean {near[0]!r}?" if near else ""))


#: No range has more points than this, whatever the flags (10^7 floats are 80 MB before any work).
MAX_RANGE_POINTS = 10_000_000


def parse_range(text, what, min_n=1, max_n=MAX_RANGE_POINTS):
    """``start:stop:n`` → n evenly spaced floats; ``what`` names the option in the message. ``n`` above
    ``max_n`` is refused before anything is allocated."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ConfigError(f"{what}: a range is start:stop:n with n an integer >= {min_n}, e.g. c2=50:200:4") from None
    if n < min_n or not (math.isfinite(start) and math.isfinite(stop)) or (min_n > 1 and start == stop):
        raise ConfigError(f"{what}: a range start:stop:n needs finite start and stop"
                          + (", start != stop" if min_n > 1 else "") + f" and n >= {min_n}")
    if n > max_n:
        raise ConfigError(f"{what}: n = {n} points in one range; allowed: at most {max_n}")
    return [float(v) for v in np.linspace(start, stop, n)] if n > 1 else [start]
