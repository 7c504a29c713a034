"""One bisection for every bracketed search of the package: the steady state's torque balance
(``models.steady_state.bisect``), the field-weakening polynomial roots and speed limit
(``electric.field_weakening``), the nameplate's leakage (``electric.nameplate``), the saturated circuit's
|I_m| (``electric.saturation``), the envelope table's region edges (``electric.current_control``) and RK4's
step limit (``models.checks``).

The rule (the textbook bisection; e.g. Press et al., *Numerical Recipes*, 3rd ed., § 9.1, cited from knowledge,
not checked): the bracket [lo, hi] holds a sign change of ``f``; its midpoint ``0.5 * (lo + hi)`` replaces the end
whose ``f`` has the same sign (sign: ``f < 0`` or not), so the change stays inside. A search for where a
condition stops holding is the same search on ``f = -1.0`` where it holds and ``+1.0`` where it does not.

Plain Python (its callers pass closures; none of them is compiled by numba).
"""
from __future__ import annotations

import itertools
import math


class NoSignChange(ValueError):
    """The bracket given to :func:`bisection` holds no sign change of its function."""


def bisection(f, lo, hi, quantity, *, f_lo=None, f_hi=None, abs_tol=0.0, rel_tol=0.0, max_halvings=200,
              keep_lo=False):
    """The point between ``lo`` and ``hi`` where ``f`` changes sign, by halving the bracket.

    Each halving takes ``mid = 0.5 * (lo + hi)``; ``f(mid)`` with the sign of ``f`` at ``lo`` moves ``lo`` to
    ``mid``, else ``hi``; an exact zero ``f(mid) == 0.0`` ends the search at ``mid``. The search stops before a
    halving when ``|hi − lo| <= max(abs_tol, rel_tol·|hi|)``, when ``mid`` rounds to an end (the bracket is two
    neighbouring floats) or after ``max_halvings`` halvings (``None``: no cap). Returns the last bracket's
    midpoint ``0.5 * (lo + hi)``, or with ``keep_lo`` its ``lo`` end (the last point found on ``lo``'s side).

    ``f_lo``, ``f_hi``: ``f`` at the ends where the caller has it (then not evaluated again, nor checked).
    ``quantity`` names what is sought, for the error. Raises :class:`NoSignChange` when ``f_lo`` and ``f_hi``
    are of one sign, neither zero, or either is NaN. ``lo`` may exceed ``hi``.
    """
    f_lo = f(lo) if f_lo is None else f_lo
    f_hi = f(hi) if f_hi is None else f_hi
    if math.isnan(f_lo) or math.isnan(f_hi) or ((f_lo < 0.0) == (f_hi < 0.0) and f_lo != 0.0 and f_hi != 0.0):
        raise NoSignChange(f"{quantity}: no sign change between {lo!r} and {hi!r} (f = {f_lo!r} and {f_hi!r}): "
                           f"a bisection needs a bracket whose ends differ in sign")
    lo_negative = f_lo < 0.0
    halvings = itertools.count() if max_halvings is None else range(max_halvings)
    for _ in halvings:
        if abs(hi - lo) <= max(abs_tol, rel_tol * abs(hi)):
            break
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        f_mid = f(mid)
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == lo_negative:
            lo = mid
        else:
            hi = mid
    return lo if keep_lo else 0.5 * (lo + hi)


__all__ = ["bisection", "NoSignChange"]
