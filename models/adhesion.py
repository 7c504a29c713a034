"""Wheel–rail adhesion laws μ(s, w): the paper's Eq. (4) and Polach's creep-force law.

Every law has the same interface, ``law.mu(s, w)``, with the longitudinal creep ``s = (r·ω − V)/V``
[–] and the slip velocity ``w = r·ω − V`` [m/s]. Eq. (4) uses only ``s``; Polach's law needs ``w`` too,
because its friction coefficient falls with the slip velocity. Both are odd in ``s``:
``μ(−s, −w) = −μ(s, w)`` (MODEL-NOTES, Equations 7).

The hot-path functions :func:`eq4_mu` and :func:`polach_mu` are plain scalar code over a coefficient
vector ``c``, so the same code serves the Exudyn user functions and the numba-compiled reference RK4.
:func:`law_mu` dispatches on the law's integer ``kind``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

KIND_EQ4 = 0
KIND_POLACH = 1


def eq4_mu(s, c):
    """Traction coefficient of the paper's Eq. (4), read as in MODEL-NOTES 7, odd in ``s``:

        μ(s) = 0.3·[a + e^(−s) + tanh((b/c)·s)/2 + d·atan(e·s) + e^(f·s)],   s ≥ 0
        μ(s) = −μ(−s),                                                     s < 0

    ``c = (a, b_c, d, e, f)``. Note the dry set gives μ(0⁺) = 0.3: the law jumps at s = 0.
    """
    if s < 0.0:
        x = -s
        sign = -1.0
    else:
        x = s
        sign = 1.0
    mu = 0.3 * (c[0] + math.exp(-x) + 0.5 * math.tanh(c[1] * x) + c[2] * math.atan(c[3] * x)
                + math.exp(c[4] * x))
    return sign * mu


def polach_mu(s, w, c):
    """Polach's creep-force law (O. Polach, Wear 258 (2005) 992–1000, Eqs. 8, 9, 13, 14), longitudinal
    creep only, as a traction coefficient F/Q:

        μ_w  = μ0·[(1 − A)·e^(−B·|w|) + A]                   friction falling with slip velocity
        ε    = (2/3)·C·π·a²·b / (Q·μ_w) · |s|                 gradient of tangential stress
        F/Q  = (2·μ_w/π)·[k_A·ε/(1 + (k_A·ε)²) + atan(k_S·ε)]
        C    = (3/8)·(G/a)·c11                               contact shear stiffness [N/m³]

    ``c = (mu0, A, B, kA, kS, stiffness)`` with ``stiffness = (2/3)·C·π·a²·b / Q`` precomputed by
    :class:`PolachLaw` (dimensionless). Odd in ``s``.
    """
    if s < 0.0:
        x = -s
        sign = -1.0
    else:
        x = s
        sign = 1.0
    mu_w = c[0] * ((1.0 - c[1]) * math.exp(-c[2] * abs(w)) + c[1])
    eps = c[5] * x / mu_w
    ka_eps = c[3] * eps
    return sign * (2.0 * mu_w / math.pi) * (ka_eps / (1.0 + ka_eps * ka_eps) + math.atan(c[4] * eps))


def eq4_dmu(s, c):
    """dμ/ds of :func:`eq4_mu` (even in s); for s = 0 the right-hand derivative."""
    x = -s if s < 0.0 else s
    sech = 1.0 / math.cosh(c[1] * x)
    ex = c[3] * x
    return 0.3 * (-math.exp(-x) + 0.5 * c[1] * sech * sech + c[2] * c[3] / (1.0 + ex * ex) + c[4] * math.exp(c[4] * x))


def polach_dmu(s, w, c):
    """(∂μ/∂s, ∂μ/∂w) of :func:`polach_mu`; both even in (s, w)."""
    x = -s if s < 0.0 else s
    aw = abs(w)
    mu0, A, B, kA, kS, stiffness = c[0], c[1], c[2], c[3], c[4], c[5]
    e = math.exp(-B * aw)
    mu_w = mu0 * ((1.0 - A) * e + A)
    eps = stiffness * x / mu_w
    ka_eps = kA * eps
    ks_eps = kS * eps
    F = ka_eps / (1.0 + ka_eps * ka_eps) + math.atan(ks_eps)
    dF = kA * (1.0 - ka_eps * ka_eps) / (1.0 + ka_eps * ka_eps) ** 2 + kS / (1.0 + ks_eps * ks_eps)
    dmu_ds = (2.0 / math.pi) * dF * stiffness
    dmu_w_daw = -mu0 * (1.0 - A) * B * e
    dmu_dw = (2.0 / math.pi) * (F - eps * dF) * dmu_w_daw
    return dmu_ds, dmu_dw


def law_dmu(kind, s, w, c):
    """(∂μ/∂s, ∂μ/∂w) of the law ``kind``; Eq. (4) does not depend on w."""
    if kind == KIND_EQ4:
        return eq4_dmu(s, c), 0.0
    return polach_dmu(s, w, c)


def law_mu(kind, s, w, c):
    """μ(s, w) of the law ``kind`` (:data:`KIND_EQ4` or :data:`KIND_POLACH`) with coefficients ``c``."""
    if kind == KIND_EQ4:
        return eq4_mu(s, c)
    return polach_mu(s, w, c)


@dataclass(frozen=True)
class Eq4Law:
    """The paper's Eq. (4) with coefficients (a, b/c, d, e, f); Table 1 gives ``DRY`` and ``WET``."""

    a: float
    b_c: float
    d: float
    e: float
    f: float
    name: str = "custom"

    kind = KIND_EQ4

    @property
    def coefficients(self) -> tuple:
        return (float(self.a), float(self.b_c), float(self.d), float(self.e), float(self.f))

    def mu(self, s, w=0.0):
        """Traction coefficient μ(s) [–]; ``w`` is accepted for interface symmetry and ignored."""
        return eq4_mu(s, self.coefficients)


#: Paper, Table 1.
EQ4_DRY = Eq4Law(a=-1.0, b_c=100.0, d=1.75, e=0.7, f=-7.0, name="dry")
EQ4_WET = Eq4Law(a=-2.0, b_c=25.0, d=1.25, e=1.0, f=-0.5, name="wet")


@dataclass(frozen=True)
class PolachLaw:
    """Polach's creep-force law (Wear 258, 2005) for one wheel, longitudinal direction.

    ==========  ======  ==========================================================================
    parameter   unit    description and source
    ==========  ======  ==========================================================================
    mu0         –       maximum friction coefficient at zero slip velocity (Polach 2005, Table 2)
    A           –       ratio μ∞/μ0 of friction at infinite to zero slip velocity (Polach 2005)
    B           s/m     exponential rate of friction decrease with slip velocity (Polach 2005)
    kA          –       reduction factor in the area of adhesion (Polach 2005)
    kS          –       reduction factor in the area of slip, kS ≤ kA ≤ 1 (Polach 2005)
    Q           N       wheel normal load
    a, b        m       contact ellipse semi-axes, longitudinal and lateral (assumed 6 mm, 5 mm:
                        Hertz contact of a ≈ 0.46 m wheel under ≈ 47 kN; see MODEL-NOTES)
    G           Pa      shear modulus of wheel and rail steel (8.0e10)
    c11         –       Kalker's longitudinal creepage coefficient (4.12 for a/b ≈ 1.2, ν = 0.28;
                        Kalker 1967 tables)
    ==========  ======  ==========================================================================

    The dry and wet parameter sets (``POLACH_DRY``, ``POLACH_WET``) are the ones Polach (2005, Table 2)
    fitted to measured locomotive creep curves; as the original could not be consulted here, they
    are quoted from the literature that reproduces that table. Change them through
    ``[track.adhesion]`` in the config.
    """

    mu0: float
    A: float
    B: float
    kA: float
    kS: float
    Q: float
    a: float = 0.006
    b: float = 0.005
    G: float = 8.0e10
    c11: float = 4.12
    name: str = "polach"

    kind = KIND_POLACH

    @property
    def shear_stiffness(self) -> float:
        """C = (3/8)·(G/a)·c11 [N/m³] (Polach 2005, Eq. 13)."""
        return 0.375 * self.G / self.a * self.c11

    @property
    def coefficients(self) -> tuple:
        stiffness = (2.0 / 3.0) * self.shear_stiffness * math.pi * self.a ** 2 * self.b / self.Q
        return (float(self.mu0), float(self.A), float(self.B), float(self.kA), float(self.kS), stiffness)

    def mu(self, s, w):
        """Traction coefficient F/Q [–] at creep ``s`` [–] and slip velocity ``w`` [m/s]."""
        return polach_mu(s, w, self.coefficients)


#: Polach (2005), Table 2, dry and wet rail (without the load Q, which the wheelset supplies).
POLACH_SETS = {
    "polach-dry": dict(mu0=0.55, A=0.40, B=0.60, kA=1.00, kS=0.40),
    "polach-wet": dict(mu0=0.30, A=0.40, B=0.20, kA=0.30, kS=0.10),
}
EQ4_SETS = {"dry": EQ4_DRY, "wet": EQ4_WET}
ADHESION_NAMES = tuple(EQ4_SETS) + tuple(POLACH_SETS)
