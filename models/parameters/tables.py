"""Sections from tables: ``{section: {key: value}}`` → the section objects, with the unknown key named
with its nearest valid one, and the layering of one table over another (file, ``--set``, ``replace``)."""
from __future__ import annotations

import dataclasses
import difflib
import functools

from electric.fieldspec import check_type, field_rules
from electric.nameplate import Nameplate, motor_from_nameplate

from .errors import ConfigError, ConfigTypeError, unknown
from .sections import SECTIONS

#: The section that gives the motor by its nameplate (electric.nameplate): derived into [motor], which then
#: takes no keys of its own.
NAMEPLATE = "nameplate"


@functools.lru_cache(maxsize=None)
def section_keys(cls) -> tuple:
    """The keys a config may set in section ``cls``: its init fields, less those derived from others."""
    derived = getattr(cls, "DERIVED", ())
    return tuple(f.name for f in dataclasses.fields(cls) if f.init and f.name not in derived)


@functools.lru_cache(maxsize=None)
def _rules_by_key(cls) -> dict:
    return {rule.name: rule for rule in field_rules(cls)}


def layered(section: str, base: dict, layer: dict) -> dict:
    """The table ``base`` of ``[section]`` with ``layer`` on top (a file over the defaults, ``--set``
    over a file, :meth:`DriveParameters.replace` over the parameters).

    The one rule of the vehicle speed: track.V and track.s0 are one quantity (V = r̄·χ·ω_e/p / (1 + s0)),
    so a layer that gives one of them alone replaces the other, and a speed V with no s0 under it leaves
    s0 unset (its default applies only without V). A layer that gives both keeps both, which the track
    refuses."""
    out = dict(base)
    if section == "track":
        if ("V" in layer) != ("s0" in layer):
            out.pop("s0" if "V" in layer else "V", None)
        out.update(layer)
        if out.get("V") is not None:
            out.setdefault("s0", None)
        return out
    out.update(layer)
    return out


def _check_keys(name, values, cls):
    """Refuse a key of ``[name]`` that ``cls`` does not have, naming the nearest valid one."""
    allowed = section_keys(cls)
    for key in values:
        if key not in allowed:
            near = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            hint = f" did you mean {name}.{near[0]}?" if near else ""
            raise ConfigError(f"unknown key {name}.{key} = {values[key]!r};{hint} "
                              f"allowed in [{name}]: {', '.join(allowed)}")


def _build(name, cls, values):
    """``cls(**values)`` of section ``[name]``, its keys and types checked first, errors as ConfigError."""
    if not isinstance(values, dict):
        raise ConfigError(f"[{name}] must be a table of keys, got {values!r}")
    _check_keys(name, values, cls)
    values = layered(name, {}, values)
    rules = _rules_by_key(cls)
    for key, value in values.items():  # before building: the electric classes raise plain TypeErrors
        if not rules[key].accepts(value):
            check_type(name, rules[key], value, ConfigTypeError)
    if isinstance(values.get("patches"), (list, tuple)):
        values["patches"] = tuple(dict(pt) if isinstance(pt, dict) else pt for pt in values["patches"])
    try:
        return cls(**values)
    except ConfigError:
        raise
    except ValueError as exc:  # the electric classes check themselves with ValueError
        raise ConfigError(str(exc)) from None
    except TypeError as exc:
        raise ConfigError(f"[{name}]: {exc}") from None


def _motor_from_nameplate(plate_table, motor_table):
    """(the motor, the Nameplate) of a ``[nameplate]`` table; a ``[motor]`` key beside it is refused by name."""
    if isinstance(motor_table, dict) and motor_table:
        keys = ", ".join(f"motor.{k}" for k in motor_table)
        raise ConfigError(f"[nameplate] given together with {keys}: the nameplate derives every [motor] key (the "
                          f"equivalent circuit Rs, Rr, Lm, Ls, Lr, pole_pairs, U, f_supply and the rating); give the "
                          f"motor by its [nameplate] or by its [motor] values, not both")
    plate = _build(NAMEPLATE, Nameplate, plate_table)
    try:
        return motor_from_nameplate(plate), plate
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


VEHICLE_ONLY_SECTIONS = ("locomotive", "axle", "trailing")  # models/vehicle.py reads these


def _key_outside_sections(name, value):
    """The message for a plain ``key = value`` above every ``[section]`` header: the section(s) that have
    the key, else the nearest key of any section."""
    homes = [s for s, cls in SECTIONS.items() if name in section_keys(cls)]
    if homes:
        hint = " or ".join(f"[{s}]" for s in homes)
        return f"{name} = {value!r:.60} stands outside any section; it belongs under {hint} ({homes[0]}.{name})"
    every = sorted({k for cls in SECTIONS.values() for k in section_keys(cls)})
    near = difflib.get_close_matches(name, every, n=1, cutoff=0.5)
    return (f"{name} = {value!r:.60} stands outside any section and is no key of any; "
            + (f"did you mean {near[0]!r}? " if near else "") + f"sections: {', '.join(f'[{s}]' for s in SECTIONS)}")


def build_sections(data: dict) -> dict:
    """The checked section objects of ``{section: {key: value}}`` (the sections given only). A
    ``[nameplate]`` table gives the ``motor`` (derived) and the ``nameplate`` it came from."""
    sections = {}
    for name, values in data.items():
        if name == NAMEPLATE:
            sections["motor"], sections[NAMEPLATE] = _motor_from_nameplate(values, data.get("motor"))
            continue
        if name in VEHICLE_ONLY_SECTIONS:
            raise ConfigError(f"[{name}] is a section of a vehicle config (a locomotive of several drives); this "
                              f"command takes one drive's config. A vehicle config runs with `wheelset-drive simulate`, "
                              f"`effort` or `runup` (docs/vehicle.md)")
        if name not in SECTIONS and not isinstance(values, dict):
            raise ConfigError(_key_outside_sections(name, values))
        if name not in SECTIONS:
            raise ConfigError(unknown("section", f"[{name}]", [f"[{s}]" for s in (*SECTIONS, NAMEPLATE)]))
        if name == "motor" and NAMEPLATE in data:
            continue
        sections[name] = _build(name, SECTIONS[name], values)
    return sections
