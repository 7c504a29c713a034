"""μ(s) of both laws against values worked out by hand from the formulas; odd symmetry."""
import math

import pytest

from models.adhesion import EQ4_DRY, EQ4_WET, Eq4Law, PolachLaw, POLACH_SETS


@pytest.mark.parametrize("law, s, expected", [
    # 0.3·[a + e^-s + tanh(b/c·s)/2 + d·atan(e·s) + e^(f·s)], by hand:
    # dry, s=0.1: 0.3·[-1 + 0.9048374 + 0.5 + 1.75·0.0698860 + 0.4965853] = 0.3071170
    (EQ4_DRY, 0.1, 0.3071170),
    # dry, s=0.3: 0.3·[-1 + 0.7408182 + 0.5 + 1.75·0.2058908 + 0.1224564] = 0.2176533
    (EQ4_DRY, 0.3, 0.2176533),
    # wet, s=0.1: 0.3·[-2 + 0.9048374 + tanh(2.5)/2 + 1.25·0.0996687 + 0.9512294] = 0.1421879
    (EQ4_WET, 0.1, 0.1421879),
    # at s = 0 the dry set gives 0.3·[-1 + 1 + 0 + 0 + 1] = 0.3 and the wet set 0
    (EQ4_DRY, 0.0, 0.3),
    (EQ4_WET, 0.0, 0.0),
])
def test_eq4_matches_hand_values(law, s, expected):
    assert law.mu(s) == pytest.approx(expected, abs=2e-7)


def test_dry_curve_shape_as_documented():
    """MODEL-NOTES 7: dry peak ≈ 0.407 at s ≈ 0.02, ≈ 0.218 around s = 0.3–0.5, rising beyond 0.5."""
    grid = [i / 1000 for i in range(1, 1001)]
    mus = [EQ4_DRY.mu(s) for s in grid]
    peak = max(mus)
    assert peak == pytest.approx(0.407, abs=1e-3)
    assert grid[mus.index(peak)] == pytest.approx(0.02, abs=3e-3)
    assert EQ4_DRY.mu(0.4) == pytest.approx(0.2127, abs=5e-4)
    assert EQ4_DRY.mu(1.0) > EQ4_DRY.mu(0.5)
    wet = [EQ4_WET.mu(s) for s in grid]
    assert max(wet) == pytest.approx(0.1426, abs=5e-4)


@pytest.mark.parametrize("law", [EQ4_DRY, EQ4_WET, Eq4Law(-1.5, 50, 1.0, 0.5, -3)])
@pytest.mark.parametrize("s", [1e-4, 0.01, 0.05, 0.2, 0.7])
def test_eq4_is_odd(law, s):
    assert law.mu(-s) == -law.mu(s)


def _polach_dry(Q=47357.5):
    return PolachLaw(**POLACH_SETS["polach-dry"], Q=Q)


def test_polach_shear_stiffness_is_kalker_form():
    law = _polach_dry()
    # C = 3/8 · G/a · c11 = 0.375 · 8e10 / 0.006 · 4.12 = 2.06e13 N/m³
    assert law.shear_stiffness == pytest.approx(2.06e13, rel=1e-12)


def test_polach_matches_hand_value():
    """Polach (2005) at s = 0.01, w = 0.0578 m/s, dry set, Q = 47357.5 N, a = 6 mm, b = 5 mm:
    μ_w = 0.55·(0.6·e^(-0.6·0.0578) + 0.4) = 0.538752;
    ε = (2/3)·2.06e13·π·0.006²·0.005/47357.5 · 0.01/μ_w = 163.987·0.01/0.538752 = 3.04383;
    F/Q = 2·μ_w/π · (ε/(1+ε²) + atan(0.4·ε)) = 0.342980·(0.296528 + 0.883182) = 0.404617."""
    law = _polach_dry()
    assert law.mu(0.01, 0.0578) == pytest.approx(0.404617, rel=2e-5)


def test_polach_initial_slope_and_sliding_limit():
    """Small creep: F/Q → (2/π)(kA + kS)·ε·μ = (2/π)(kA + kS)·stiffness·s, independent of μ.
    Large creep: F/Q → μ_w = μ0·((1 − A)·e^(−B·w) + A)."""
    law = _polach_dry()
    mu0, A, B, kA, kS, stiffness = law.coefficients
    s = 1e-7
    assert law.mu(s, 0.0) / s == pytest.approx(2 / math.pi * (kA + kS) * stiffness, rel=1e-6)
    w = 3.0
    big = 1e4  # ε so large that kA·ε/(1+(kA·ε)²) → 0 and atan(kS·ε) → π/2
    mu_w = mu0 * ((1 - A) * math.exp(-B * w) + A)
    assert law.mu(big, w) == pytest.approx(mu_w, rel=1e-5)


@pytest.mark.parametrize("s, w", [(0.01, 0.06), (0.2, 1.2), (0.5, 3.0)])
def test_polach_is_odd(s, w):
    law = _polach_dry()
    assert law.mu(-s, -w) == -law.mu(s, w)


def test_polach_falls_with_slip_velocity():
    """The falling branch comes from μ(w): at the same creep a higher slip velocity gives less force."""
    law = _polach_dry()
    assert law.mu(0.2, 2.0) < law.mu(0.2, 0.5)


# -- the registry ------------------------------------------------------------------------------------
from models import adhesion  # noqa: E402


def test_the_table_width_is_the_widest_law_of_the_package():
    assert adhesion.N_COEFFS == max(law.N_COEFFS for law in adhesion.LAWS) == 6
    assert [law.kind for law in adhesion.LAWS] == list(range(len(adhesion.LAWS)))
    for name in adhesion.set_names():
        law = adhesion.make_law(name, 47357.5)
        assert len(law.coefficients) == law.N_COEFFS <= adhesion.N_COEFFS


@pytest.mark.parametrize("name", adhesion.ADHESION_NAMES)
@pytest.mark.parametrize("s", [0.003, 0.05, 0.3, -0.2])
def test_every_law_of_the_registry_is_odd_and_its_derivatives_are_its_slopes(name, s):
    law = adhesion.make_law(name, 47357.5)
    w, h = 5.78 * s, 1e-7
    assert law.mu(-s, -w) == -law.mu(s, w)
    mu_s, mu_w = law.dmu(s, w)
    assert mu_s == pytest.approx((law.mu(s + h, w) - law.mu(s - h, w)) / (2 * h), rel=1e-5, abs=1e-7)
    assert mu_w == pytest.approx((law.mu(s, w + h) - law.mu(s, w - h)) / (2 * h), rel=1e-5, abs=1e-7)
    if not law.USES_SLIP_VELOCITY:
        assert mu_w == 0.0 and law.mu(s, 0.0) == law.mu(s, 3.0)


def test_a_compile_time_kind_compiles_only_its_law():
    """The specialised kernels pass the law's kind as a constant: the dispatch chain folds to that law
    (Eq. 4 alone calls tanh, Polach's law alone does not)."""
    from numba import njit

    from models.compiled import mu

    def only(kind):
        @njit
        def f(s, w, c):
            return mu(kind, s, w, c)
        f(0.1, 0.5, (0.1, 0.2, 0.3, 0.4, 0.5, 0.6))
        return f.inspect_llvm(f.signatures[0])
    assert "tanh" in only(adhesion.KIND_EQ4)
    assert "tanh" not in only(adhesion.KIND_POLACH) and "atan" in only(adhesion.KIND_POLACH)
