"""electric.bisection against closed forms: the cube root of 2, √2 as the edge of a condition, the
halving count, and the refusal of a bracket without a sign change."""
import math

import pytest

from electric.bisection import NoSignChange, bisection

CBRT2 = 1.2599210498948731647672106  # 2^(1/3), the real root of x³ − 2 (closed form)


def test_the_cube_root_of_two_to_the_tolerance():
    calls = []

    def f(x):
        calls.append(x)
        return x ** 3 - 2.0
    x = bisection(f, 1.0, 2.0, "the cube root of 2", abs_tol=1e-9)
    assert abs(x - CBRT2) <= 0.5e-9  # the midpoint of a bracket no wider than the tolerance
    assert len(calls) == 2 + 30  # the two ends, then halvings until 2^-30 <= 1e-9 < 2^-29: no more


def test_the_cube_root_of_two_to_rounding_and_from_either_end():
    for lo, hi in ((1.0, 2.0), (2.0, 1.0), (0.0, 10.0)):
        x = bisection(lambda x: x ** 3 - 2.0, lo, hi, "the cube root of 2")
        assert abs(x - CBRT2) <= 2 * math.ulp(CBRT2)


def test_the_edge_of_a_condition_keeps_the_side_where_it_holds():
    x = bisection(lambda x: -1.0 if x * x <= 2.0 else 1.0, 1.0, 2.0, "√2", f_lo=-1.0, f_hi=1.0, rel_tol=1e-12,
                  keep_lo=True)
    assert x * x <= 2.0
    assert 0.0 <= math.sqrt(2.0) - x <= 1e-12 * 1.5


def test_an_exact_zero_ends_the_search_and_the_halvings_are_capped():
    calls = []

    def f(x):
        calls.append(x)
        return x - 0.5
    assert bisection(f, 0.0, 1.0, "one half", f_lo=-0.5, f_hi=0.5) == 0.5 and calls == [0.5]
    calls.clear()
    x = bisection(f, 0.0, 0.9, "one half", f_lo=-0.5, f_hi=0.4, max_halvings=10)
    assert len(calls) == 10  # the ends were given: one evaluation per halving
    assert abs(x - 0.5) <= 0.9 / 2 ** 11


def test_a_bracket_without_a_sign_change_is_refused_with_the_quantity_named():
    with pytest.raises(NoSignChange, match=r"the cube root of 2: no sign change between 2\.0 and 3\.0"):
        bisection(lambda x: x ** 3 - 2.0, 2.0, 3.0, "the cube root of 2")
    with pytest.raises(NoSignChange, match="the flux"):
        bisection(lambda x: math.nan, 0.0, 1.0, "the flux", f_lo=-1.0)
    assert issubclass(NoSignChange, ValueError)
