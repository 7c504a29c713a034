"""Parameters declared with their unit, source and allowed values, next to the field, and one check
that reads them.

A parameter class is a frozen dataclass whose fields are made with :func:`param`::

    @dataclass(frozen=True)
    class Drivetrain:
        k1: float = param(3.0e6, "Nm/rad", "disc clutch stiffness, paper Sec. 3", gt=0)

The declaration (:class:`Spec`, in the field's ``metadata``) gives the docstring table's row
(:func:`table`, :func:`documented`) and the checks (:func:`check_fields`): the value's type, read from
the resolved annotation (``float`` a real number but not a bool, ``int`` an integer, ``float | None``
also None, ...); its bounds (``gt``, ``ge``, ``lt``, ``le``: a number, or a (number, message) pair
when the bound needs its reason in the message); or its allowed values (``choices``, with ``reason``
when the refusal needs its own words). Rules that join several fields are the class's own
(``models.parameters`` lists them per section).

It lives in ``electric/`` (layer 0, no ``models`` import) so that the motor and the inverter classes can
declare their parameters the same way; the error types are the caller's (``ValueError`` and
:class:`ParameterTypeError` by default; ``models.parameters`` passes its ``ConfigError`` types).
"""
from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import numbers
import inspect
import textwrap
import types
import typing
from dataclasses import dataclass, field

SPEC = "spec"  # the metadata key of a field's Spec


class ParameterTypeError(TypeError, ValueError):
    """A parameter of the wrong type: a ``TypeError``, and a ``ValueError`` too, because the electric
    classes refused every bad value with ``ValueError`` before they declared their fields."""


@dataclass(frozen=True)
class Spec:
    """A parameter's unit, description and source, and what it may be. A bound is a number, or a
    (number, message) pair: the message then replaces the generic "must be a finite number > 0"."""

    unit: str
    doc: str
    gt: object = None
    ge: object = None
    lt: object = None
    le: object = None
    choices: tuple = ()
    reason: str = ""         # a value outside the choices: the message says this instead of "allowed: ..."
    finite: bool = True      # a number must be finite (False: a rule of the class checks it)
    fallback: str = ""       # an optional field left out (None) takes this field's value
    allowed: str = ""        # the table's "allowed" text, where the bounds alone would mislead
    default_text: str = ""   # the table's "default" text, where the value's own reads badly


def param(default, unit, doc, **checks):
    """A dataclass field with its :class:`Spec` (``unit``, ``doc``: description and source; ``checks``:
    the other :class:`Spec` fields)."""
    return field(default=default, metadata={SPEC: Spec(unit, doc, **checks)})


def spec_of(f: dataclasses.Field) -> Spec | None:
    return f.metadata.get(SPEC)


# ----------------------------------------------------------------------------------------------
# Types, from the resolved annotations
# ----------------------------------------------------------------------------------------------
def _is_number(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_integer(v):
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _is_plain_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_plain_integer(v):
    return isinstance(v, int) and not isinstance(v, bool)


#: the numeric type checks, each with the classes its quick path takes without asking (a bool is an int)
_NUMERIC = {_is_number: (float, int), _is_plain_number: (float, int), _is_integer: (int,), _is_plain_integer: (int,)}

_TYPE_RULES = {
    float: (_is_number, "a number (int or float, not a bool)"),
    int: (_is_integer, "an integer (not a bool)"),
    str: (lambda v: isinstance(v, str), "a string"),
    bool: (lambda v: isinstance(v, bool), "true or false"),
}


#: Python's own int and float only (numpy scalars refused): a class whose values go to numba constants as
#: they are says ``FIELD_TYPES = PLAIN_TYPES`` (the electric classes; a float32 would compile a float32 kernel)
PLAIN_TYPES = {**_TYPE_RULES, float: (_is_plain_number, _TYPE_RULES[float][1]),
               int: (_is_plain_integer, _TYPE_RULES[int][1])}


def _type_rule(hint, rules=_TYPE_RULES):
    """(predicate, description, optional) of an annotation, or None where the class checks the value
    itself (``object``, ``tuple``)."""
    optional = False
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        args = set(typing.get_args(hint))
        optional = type(None) in args
        args.discard(type(None))
        if len(args) != 1:
            return None
        hint = args.pop()
    rule = rules.get(hint)
    return None if rule is None else (*rule, optional)


@dataclass(frozen=True)
class _FieldRule:
    name: str
    default: object
    type_rule: tuple | None
    spec: Spec | None
    accepts: object  # value -> True if it passes every check (the fast path; the messages come from the checks)


def _number_accepts(fast, slow, lo, lo_open, hi, hi_open):
    """``v -> lo <(=) v <(=) hi`` as one chained comparison for a value of a ``fast`` class (False for
    NaN, and for ±inf unless a bound is closed at it, which :func:`_accepts` never asks for), ``slow(v,
    within)`` for any other. Four closures, not one with flags: a stability map builds thousands of sets."""
    if lo_open and hi_open:
        return lambda v: lo < v < hi if v.__class__ in fast else slow(v, lambda x: lo < x < hi)
    if lo_open:
        return lambda v: lo < v <= hi if v.__class__ in fast else slow(v, lambda x: lo < x <= hi)
    if hi_open:
        return lambda v: lo <= v < hi if v.__class__ in fast else slow(v, lambda x: lo <= x < hi)
    return lambda v: lo <= v <= hi if v.__class__ in fast else slow(v, lambda x: lo <= x <= hi)


def _accepts(type_rule, spec):
    """A quick yes of :func:`check_type` and :func:`check_value` together, made once per field: a
    stability map builds thousands of parameter sets. It may say no where they would pass (they then
    run, and pass), never yes where they would refuse."""
    is_type, _, optional = type_rule if type_rule is not None else (None, None, True)
    fast = _NUMERIC.get(is_type, ())  # the classes whose type needs no asking (a bool's class is bool)
    choices = spec.choices if spec is not None else ()
    lo = hi = None
    if spec is not None and not choices and fast:
        lo = _bound(spec.gt if spec.gt is not None else spec.ge)[0]
        hi = _bound(spec.lt if spec.lt is not None else spec.le)[0]
    if lo is not None or hi is not None or (fast and spec is not None and not choices and spec.finite):
        # a bounded (or only finite) number: NaN and ±inf say no here; the checks say whether and why
        lo_x, hi_x = (-math.inf if lo is None else lo), (math.inf if hi is None else hi)

        def slow(v, within):
            return within(v) if is_type(v) else v is None and optional
        return _number_accepts(fast, slow, lo_x, spec.gt is not None or lo_x == -math.inf, hi_x,
                               spec.lt is not None or hi_x == math.inf)

    def accepts(v):
        if v is None:
            return optional
        if is_type is not None and v.__class__ not in fast and not is_type(v):
            return False
        return not choices or v in choices

    return accepts


@functools.lru_cache(maxsize=None)
def _quick(cls) -> tuple:
    """(name, accepts) of the init fields of ``cls``: :func:`check_fields`'s fast path."""
    return tuple((rule.name, rule.accepts) for rule in field_rules(cls))


@functools.lru_cache(maxsize=None)  # per class: a stability map builds thousands of parameter sets
def field_rules(cls) -> tuple:
    """The checks of the init fields of ``cls``, read once from its fields and resolved annotations."""
    hints = typing.get_type_hints(cls)
    types_ = getattr(cls, "FIELD_TYPES", _TYPE_RULES)
    rules = []
    for f in dataclasses.fields(cls):
        if f.init:
            type_rule, spec = _type_rule(hints.get(f.name), types_), spec_of(f)
            rules.append(_FieldRule(f.name, f.default, type_rule, spec, _accepts(type_rule, spec)))
    return tuple(rules)


# ----------------------------------------------------------------------------------------------
# The check
# ----------------------------------------------------------------------------------------------
def _refuse_choice(section, rule, value, error, tail=""):
    near = difflib.get_close_matches(value, [str(c) for c in rule.spec.choices], n=1, cutoff=0.5) \
        if isinstance(value, str) else ()
    hint = f"did you mean {near[0]!r}? " if near else ""
    allowed = rule.spec.reason or f"allowed: {', '.join(map(repr, rule.spec.choices))}"
    raise error(f"{section}.{rule.name} = {value!r}: {hint}{allowed}{tail}")


def _bounds_text(spec: Spec | None) -> str:
    """A number's declared bounds for a type error's message: " > 0", " in (0, 1]"; "" if none, or if
    the table's text says more than the bounds (``allowed``: the value message gives it)."""
    if spec is None or spec.allowed or not any(b is not None for b in (spec.gt, spec.ge, spec.lt, spec.le)):
        return ""
    text = allowed_text(spec)
    return f" in {text}" if text[0] in "([" else f" {text}"


def check_type(section, rule: _FieldRule, value, type_error=ParameterTypeError):
    """Refuse ``value`` of field ``rule`` of ``[section]`` if its type is not the annotation's (for a
    field with choices, naming them)."""
    if rule.type_rule is None:
        return
    ok, what, optional = rule.type_rule
    if ok(value) or (optional and value is None):
        return
    default = rule.default if rule.default is not dataclasses.MISSING else None
    if rule.spec is not None and rule.spec.choices:
        _refuse_choice(section, rule, value, type_error, f"; default {default!r}" if default is not None else "")
    what += _bounds_text(rule.spec)
    if value is None:
        raise type_error(f"{section}.{rule.name} is missing (given as none): must be {what}"
                         + (f", e.g. the default {default!r}" if default is not None else ""))
    raise type_error(f"{section}.{rule.name} = {value!r} ({type(value).__name__}): must be {what}"
                     + (" or None (left out)" if optional else "")
                     + (f"; default {default!r}" if default is not None else ""))


def _bound(bound):
    return bound if isinstance(bound, tuple) else (bound, None)


def check_value(section, rule: _FieldRule, value, value_error=ValueError):
    """Refuse ``value`` of field ``rule`` of ``[section]`` outside its declared bounds or choices (its
    type already checked)."""
    spec = rule.spec
    if spec is None or value is None:
        return
    if spec.choices:
        if value not in spec.choices:
            _refuse_choice(section, rule, value, value_error)
        return
    if rule.type_rule is None or rule.type_rule[0] not in _NUMERIC:
        return  # bounds are for numbers: a field of another type is checked by the class's rules
    where = f"{section}.{rule.name} = {value!r}"
    unit = f" {spec.unit}" if spec.unit not in ("", "–") else ""
    tail = f" (or left out, to take {section}.{spec.fallback})" if spec.fallback else ""

    def refuse(op, bound):
        limit, message = _bound(bound)
        if message:
            raise value_error(f"{where}{unit}: {message}")
        raise value_error(f"{where}: must be a finite number {op} {limit:g}{tail}")

    lower = ((">", spec.gt) if spec.gt is not None else (">=", spec.ge) if spec.ge is not None else None)
    if not math.isfinite(value):
        if not spec.finite:
            return  # the class's own rule refuses it, with its reason
        if lower:
            refuse(*lower)
        raise value_error(f"{where}: must be a finite number" + (f" [{spec.unit}]" if unit else "") + tail)
    for op, bound, fails in ((">", spec.gt, lambda v, b: not v > b), (">=", spec.ge, lambda v, b: not v >= b),
                             ("<", spec.lt, lambda v, b: not v < b), ("<=", spec.le, lambda v, b: not v <= b)):
        if bound is not None and fails(value, _bound(bound)[0]):
            refuse(op, bound)


def check_fields(section, obj, value_error=ValueError, type_error=ParameterTypeError):
    """Check every init field of the dataclass ``obj`` (the section ``[section]``) against its
    annotation and its :class:`Spec`: all types first, then the bounds and choices."""
    values = obj.__dict__
    for name, accepts in _quick(type(obj)):
        if not accepts(values[name]):
            break
    else:
        return
    rules = field_rules(type(obj))
    for rule in rules:
        check_type(section, rule, values[rule.name], type_error)
    for rule in rules:
        if rule.spec is not None:
            check_value(section, rule, values[rule.name], value_error)


# ----------------------------------------------------------------------------------------------
# The docstring table
# ----------------------------------------------------------------------------------------------
def default_text(value):
    """A default as the table shows it: TOML-like, floats short (3e6, 1e-4)."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        plain = repr(value).removesuffix(".0")
        mantissa, exponent = f"{value:.15e}".split("e")
        short = f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
        return plain if "e" not in plain and len(plain) <= max(len(short), 5) else short  # 3000, 20000, 3e6
    if isinstance(value, (tuple, list)) and not value:
        return "[]"
    return repr(value)


def allowed_text(spec: Spec) -> str:
    """What a value may be, as the table shows it: ``> 0``, ``[0, 1)``, ``"line" | "foc"``."""
    if spec.allowed:
        return spec.allowed
    if spec.choices:
        return " | ".join(f'"{c}"' for c in spec.choices)
    lo = ("(", _bound(spec.gt)[0]) if spec.gt is not None else ("[", _bound(spec.ge)[0]) if spec.ge is not None \
        else None
    hi = (")", _bound(spec.lt)[0]) if spec.lt is not None else ("]", _bound(spec.le)[0]) if spec.le is not None \
        else None
    if lo and hi:
        return f"{lo[0]}{lo[1]:g}, {hi[1]:g}{hi[0]}"
    if lo:
        return f"{'>' if lo[0] == '(' else '>='} {lo[1]:g}"
    if hi:
        return f"{'<' if hi[0] == ')' else '<='} {hi[1]:g}"
    return "finite" if spec.finite else ""


TABLE_WIDTH = 108


def table(cls, width=TABLE_WIDTH) -> str:
    """The reStructuredText table (name, unit, default, allowed, description and source) of the fields
    of ``cls`` that have a :class:`Spec`; long cells wrap."""
    rows = [(f.name, s.unit, s.default_text or default_text(f.default),
             "true | false" if isinstance(f.default, bool) and not s.allowed else allowed_text(s), s.doc)
            for f in dataclasses.fields(cls) for s in [spec_of(f)] if s is not None]
    if not rows:
        return ""
    header = ("name", "unit", "default", "allowed", "description and source")
    caps = (30, 10, 14, 18)
    widths = [max(len(header[i]), min(caps[i], max(len(r[i]) for r in rows)),
                  max(len(word) for r in rows for word in r[i].split() or [""])) for i in range(4)]
    widths.append(max(30, width - sum(widths) - 2 * 4))
    rule = "  ".join("=" * w for w in widths)
    lines = [rule, "  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip(), rule]
    for row in rows:
        cells = [textwrap.wrap(text, w, break_on_hyphens=False, break_long_words=False) or [""] for text, w in zip(row, widths)]
        for k in range(max(map(len, cells))):
            lines.append("  ".join((c[k] if k < len(c) else "").ljust(w) for c, w in zip(cells, widths)).rstrip())
    lines.append(rule)
    return "\n".join(lines)


def documented(cls):
    """Class decorator: the class docstring followed by its :func:`table` (so ``help(cls)`` lists every
    parameter with its unit, default, allowed values and source)."""
    text = table(cls)
    if cls.__doc__ is not None and text:  # python -OO drops docstrings
        cls.__doc__ = inspect.cleandoc(cls.__doc__) + "\n\n" + text + "\n"
    return cls
