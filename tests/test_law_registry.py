"""A law is one unit (issue 19): a law defined in this file alone, registered, runs through the reference
solver, Exudyn (symbolic and Python user functions), the config and the stability model's analytic
Jacobian, without a line of the package naming it.

The law: a saturating arctangent whose friction falls with the slip velocity,

    μ(s, w) = μ_max / (1 + β·|w|) · (2/π)·atan(k·s)

smooth in s, odd in (s, w), with the initial slope (2/π)·μ_max·k at w = 0."""
import math
from dataclasses import dataclass

import numpy as np
import pytest
from finite_difference import sync_frame_jacobians

from models import ConfigError, DriveParameters, adhesion, loads_config, simulate
from models.analysis import stability as st
from models.laws.base import AdhesionLaw, LawConfigError
from models.timeseries import STATES


def atan_mu(s, w, c):
    return c[0] / (1.0 + c[2] * abs(w)) * (2.0 / math.pi) * math.atan(c[1] * s)


def atan_dmu(s, w, c):
    g = c[0] / (1.0 + c[2] * abs(w))
    ks = c[1] * s
    dmu_ds = g * (2.0 / math.pi) * c[1] / (1.0 + ks * ks)
    sign_w = 1.0 if w >= 0.0 else -1.0
    dmu_dw = -g * c[2] * sign_w / (1.0 + c[2] * abs(w)) * (2.0 / math.pi) * math.atan(ks)
    return dmu_ds, dmu_dw


def atan_symbolic(s, w, c):
    from exudyn import symbolic as esym
    return c[0] / (1.0 + c[2] * esym.abs(w)) * (2.0 / math.pi) * esym.atan(c[1] * s)


@dataclass(frozen=True)
class AtanLaw(AdhesionLaw):
    """μ = μ_max/(1 + β·|w|)·(2/π)·atan(k·s): mu_max [–], k [–], beta [s/m] (assumed, a test law)."""

    mu_max: float
    k: float
    beta: float = 0.1
    name: str = "atan"

    NAME = "atan"
    N_COEFFS = 3
    USES_SLIP_VELOCITY = True
    SETS = {"atan-dry": dict(mu_max=0.3, k=50.0, beta=0.1)}
    TABLE_KEYS = ("mu_max", "k")
    TABLE_OPTIONAL = ("beta",)
    TABLE_LABEL = "atan"
    scalar_mu = staticmethod(atan_mu)
    scalar_dmu = staticmethod(atan_dmu)
    symbolic = staticmethod(atan_symbolic)

    @property
    def coefficients(self):
        return (float(self.mu_max), float(self.k), float(self.beta))

    @classmethod
    def from_set(cls, name, normal_force):
        return cls(**cls.SETS[name], name=name)

    @classmethod
    def from_table(cls, values, normal_force, key):
        if not values["mu_max"] > 0 or not values["k"] > 0 or not values.get("beta", 0.0) >= 0:
            raise LawConfigError(f"{key}: mu_max > 0, k > 0 and beta >= 0 required")
        return cls(**values, name="atan-custom")


@pytest.fixture(autouse=True, scope="module")
def atan_registered():
    before = adhesion.registry_stamp()
    adhesion.register(AtanLaw)
    yield
    adhesion.unregister(AtanLaw)
    assert adhesion.registry_stamp() == before  # the other tests see the package's laws alone


def test_registered_law_matches_hand_value():
    # s = 0.1, w = 0.578 m/s: atan(5) = 1.3734008, (2/π)·atan(5) = 0.8743341, 0.3/(1 + 0.0578) = 0.2836075
    law = adhesion.make_law("atan-dry", 47e3)
    assert law.mu(0.1, 0.578) == pytest.approx(0.2836075 * 0.8743341, rel=1e-7)
    assert law.mu(-0.1, -0.578) == -law.mu(0.1, 0.578)
    assert adhesion.law_mu(law.kind, 0.1, 0.578, law.coefficients) == law.mu(0.1, 0.578)
    # the compiled dispatch (the reference kernels' law) gives the same numbers
    from models.compiled import mu_vector
    s = np.array([-0.3, -0.01, 0.0, 0.02, 0.1, 0.6])
    w = 5.78 * s
    got = mu_vector(law.kind, s, w, law.coefficients)
    assert np.array_equal(got, [law.mu(a, b) for a, b in zip(s, w)])


def test_registration_reaches_the_config_and_its_messages():
    p = loads_config("", ['track.adhesion="atan-dry"', "track.adhesion_r={mu_max=0.25, k=40.0}"])
    assert isinstance(p.adhesion_law("l"), AtanLaw) and p.adhesion_law("r").coefficients == (0.25, 40.0, 0.1)
    with pytest.raises(ConfigError, match="did you mean 'atan-dry'"):
        loads_config("", ['track.adhesion="atan-dri"'])
    with pytest.raises(ConfigError, match=r"\{mu_max, k\} plus optional \{beta\} \(atan\)"):
        loads_config("", ["track.adhesion={mu_max=0.25}"])
    with pytest.raises(ConfigError, match="mu_max > 0"):
        loads_config("", ["track.adhesion={mu_max=-0.25, k=40.0}"])
    # a law from outside the package gets a kind of its own, drawn from its code
    assert AtanLaw.kind >= adhesion.REGISTERED_KIND_BASE
    assert adhesion.law_of_kind(AtanLaw.kind) is AtanLaw


def test_a_law_with_more_coefficients_than_the_tables_hold_is_refused():
    wide = type("WideLaw", (AtanLaw,), {"NAME": "wide", "N_COEFFS": adhesion.N_COEFFS + 1, "SETS": {}})
    with pytest.raises(ValueError, match="N_COEFFS"):
        adhesion.register(wide)
    with pytest.raises(ValueError, match="NAME = 'eq4'"):
        adhesion.register(type("Again", (AtanLaw,), {"NAME": "eq4", "SETS": {}}))


RUN = ['track.adhesion="atan-dry"', "track.adhesion_r={mu_max=0.25, k=40.0}", "simulation.t_end=0.25",
       "simulation.output_dt=5e-4", 'initial.currents="steady-state"', "initial.twist0=1e-4"]


def test_exudyn_equals_reference_with_the_registered_law():
    """The tolerance of tests/test_contact.py's cross-checks: 1e-6 of each column's largest value."""
    from models import exudyn_solver
    p = loads_config("", RUN)
    ref = simulate(p, "reference", progress=False).timeseries
    exu = simulate(p, "exudyn-rk4", progress=False).timeseries
    py = exudyn_solver.simulate(p, progress=False, creep_function="python").timeseries
    assert len(ref) == len(exu) == len(py)
    assert np.max(np.abs(ref["T_creep_l"])) > 1e3  # the law carries the drive
    for col in STATES + ("T_creep_l", "T_creep_r", "slip_l", "slip_r", "T_motor"):
        scale = max(np.max(np.abs(ref[col])), 1e-9)
        for other in (exu, py):
            assert np.max(np.abs(ref[col] - other[col])) <= 1e-6 * scale, col


@pytest.mark.parametrize("s", [0.003, 0.02, 0.2, 0.6, -0.1])
def test_registered_law_slopes_match_finite_differences(s):
    law = adhesion.make_law("atan-dry", 47e3)
    w, h = 5.78 * s, 1e-7
    mu_s, mu_w = adhesion.law_dmu(law.kind, s, w, law.coefficients)
    assert mu_s == pytest.approx((law.mu(s + h, w) - law.mu(s - h, w)) / (2 * h), rel=1e-5, abs=1e-7)
    assert mu_w == pytest.approx((law.mu(s, w + h) - law.mu(s, w - h)) / (2 * h), rel=1e-5, abs=1e-7)


def test_stability_jacobian_with_the_registered_law_matches_finite_differences():
    p = DriveParameters().replace(track=dict(adhesion="atan-dry"), drivetrain=dict(k2=3e7, c3=80.0, I_kr=70.0))
    op, J, Jn = sync_frame_jacobians(p)
    assert np.max(np.abs(J - Jn)) < 1e-6 * np.max(np.abs(J))
    # the creep damping of the law enters: its slope at the operating point, through ∂μ/∂s and ∂μ/∂w
    assert op.T_creep_l == pytest.approx(p.wheelset.r * p.normal_force * p.adhesion_law().mu(op.creep_l, op.creep_l * p.V),
                                         rel=1e-12)
