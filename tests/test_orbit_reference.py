"""The scalar exact orbit against an independent 50-digit mpmath reference
(tests/mpref.py), issue 10, on two paths: the public ``granosc.orbit`` (which
may hand a point to the array engine) and the quadrature of ``orbit_of``
(what ``granosc.orbit`` was, and falls back to).

Periods and amplitudes must equal the reference to 1e-12 (relative) on fig. 4,
fig. 6 over K from 1e4 to 1e7 mg/d (starts on both sides of the chain edge
nu*, turning points down to 1e-9 from it on both sides), force chains with the
full Hertz law, a non-polynomial branch law (kinetic theory, across its
Torquato kink) and random cubics; and everywhere ``|T - T_ref| <=
max(quadrature_error, 1e-12 T)``: the error granosc claims is honest.  Orbits
within 1e-6 (relative to the well's depth) of a separatrix energy must be
flagged ``near_separatrix`` and right to their claimed error, or refused
(an AnalysisError, or kind ``separatrix``: "on the separatrix as far as
numbers tell"), never a plain number.  Cases the paths fail today are strict
xfails with the discrepancy measured (:data:`KNOWN_FAILURES`; none today).

The reference is checked first on its own: against the closed form of a
quartic potential's period (a complete elliptic integral), against the
harmonic period of a linear law, and its exact (polynomial) and fitted paths
against plain quadrature.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mpmath
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.orbits import OrbitProblem, orbit_of
from granosc.errors import AnalysisError

from .conftest import D, G, H0, PHI, RHO, ROOTS
from .mpref import DPS, ReferenceOrbit, reference_model, reference_orbit

#: The accuracy issue 10 asks of periods and amplitudes (relative).
RTOL = 1e-12
#: What the reference must reach against closed forms and its own other paths
#: (relative): far below RTOL, a few digits short of DPS for the guard's sake.
REFERENCE_RTOL = mpmath.mpf(10) ** -(DPS - 5)
#: Stiffnesses of fig. 6, in m g/d (the paper's 2e4, 2e5, 2e6 and the range of the issue's sweep).
K_VALUES = (1e4, 1e5, 2e5, 1e6, 1e7)
#: Distances of a turning point from the chain edge nu* (volume fraction).
KINK_OFFSETS = (1e-5, 1e-7, 1e-9)
#: Distances of an orbit's energy from a separatrix's, relative to the depth of the well it starts in.
SEPARATRIX_GAPS = (1e-6, 1e-9)


# -- models ---------------------------------------------------------------------------------------


def mg_per_d(model) -> float:
    """The unit m g/d of stiffness (N/m) of a model's layer, ``m = rho_s pi d^3/6``."""
    d, rho, g = model.number("d"), model.number("rho_s"), model.number("g")
    return rho * math.pi * d**3 / 6 * g / d


@functools.cache
def fig6(k_mgd: float = 2e5):
    """The fig. 6 model with the chains' K in m g/d."""
    model = granosc.scenario_model("fig6").model
    return model if k_mgd == 2e5 else model.with_parameter("K", k_mgd * mg_per_d(model))


@functools.cache
def fig4(nu0: float | None = None):
    model = granosc.scenario_model("fig4").model
    return model if nu0 is None else model.with_layer(nu0=nu0)


def layer(nu0: float = ROOTS[1]) -> granosc.Layer:
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=nu0)


@functools.cache
def hertz(G_modulus: float, psi: float, nu_star: float):
    """The fig. 6 cubic with chains of the full Hertz law ``(nu - nu*)^(3/2)``."""
    return granosc.Model(
        granosc.scenario_model("fig6").model.laws[0]
        + granosc.law("hertz_nonlinear", G=G_modulus, psi=psi, nu_star=nu_star),
        layer(),
    )


@functools.cache
def kinetic():
    """Kinetic theory alone (Torquato's g0: a kink at 0.49, a pole at nu_rcp = 0.636), nu0 = 0.5."""
    return granosc.Model(granosc.law("kinetic_random"), layer(0.5))


def nu_star(model) -> float:
    """The chain edge of a model, as the model has it."""
    (edge,) = [e.nu for e in model.edges if e.side == "lower"]
    return edge


# -- comparison ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """granosc's orbit against the reference's: relative differences of period and amplitude."""

    orbit: granosc.analysis.orbits.Orbit
    reference: ReferenceOrbit
    period: float
    amplitude: float

    def describe(self) -> str:
        o, r = self.orbit, self.reference
        return (
            f"period granosc {o.period!r} reference {mpmath.nstr(r.period, 20)} (relative {self.period:.3e}, "
            f"quadrature_error claims {o.quadrature_error:.3e} s, off by {abs(o.period - float(r.period)):.3e} s); "
            f"amplitude granosc {o.amplitude!r} reference {mpmath.nstr(r.amplitude, 20)} "
            f"(relative {self.amplitude:.3e}); turning points granosc ({o.nu_min!r}, {o.nu_max!r}) reference "
            f"({mpmath.nstr(r.nu_min, 20)}, {mpmath.nstr(r.nu_max, 20)})"
        )


def relative(x: float, ref) -> float:
    return float(abs((mpmath.mpf(x) - ref) / ref))


#: The scalar paths: the public ``granosc.orbit`` (which may hand the point to the
#: array engine) and the quadrature of :func:`granosc.analysis.orbits.orbit_of`
#: (what ``granosc.orbit`` was, and falls back to).
PATHS = ("orbit", "orbit_of")


@pytest.fixture(params=PATHS)
def path(request):
    return request.param


def scalar_orbit(path: str, model, nu: float, rate: float = 0.0):
    if path == "orbit":
        return granosc.orbit(model, nu, rate)
    return orbit_of(OrbitProblem.of_model(model), nu, rate)


@functools.cache
def reference(model, nu, rate=0.0) -> ReferenceOrbit:
    """The reference orbit, once per state (both paths compare with it)."""
    r = reference_orbit(model, nu, rate)
    assert r.period_error <= REFERENCE_RTOL * r.period, "the reference itself is not converged"
    return r


@functools.cache
def compare(path: str, model, nu: float, rate: float = 0.0) -> Comparison:
    o = scalar_orbit(path, model, nu, rate)
    r = reference(model, nu, rate)
    assert str(o.kind) == "periodic", f"granosc says {o.kind} for a bounded orbit: {o}"
    return Comparison(
        orbit=o, reference=r, period=relative(o.period, r.period), amplitude=relative(o.amplitude, r.amplitude)
    )


#: Cases the scalar paths fail, by test name, with the discrepancy measured
#: (2026-12-15 06:45 UTC, at 164f95a: granosc.orbit hands a point to the array
#: engine of granosc/numeric/batch.py and falls back to orbit_of).  Each is a
#: strict xfail: a fix makes it fail until its entry is removed.  All 43 went
#: on 2026-12-15 (11:00-11:30 UTC, none left): orbit_of's turning points corrected to where
#: U = E (orbits._TurningPoint), numeric non-polynomial branches compiled from
#: their exact form with exact edge offsets, polynomial branches past nu0 in
#: Taylor form about their edge, p1 at offsets from each piece's start
#: (numeric.compile.about, numeric.quadrature.integral_from), and an orbit
#: turning within rounding of a saddle refused as the engine refuses it.
KNOWN_FAILURES: dict[str, str] = {}


@pytest.fixture(autouse=True)
def known_failure(request):
    """Marks a case of :data:`KNOWN_FAILURES` as a strict xfail."""
    reason = KNOWN_FAILURES.get(request.node.name)
    if reason:
        request.node.add_marker(pytest.mark.xfail(strict=True, reason=reason))


def assert_exact(c: Comparison) -> None:
    """Period and amplitude to RTOL, the same edges crossed, and an honest error claim."""
    o, r = c.orbit, c.reference
    assert c.period <= RTOL and c.amplitude <= RTOL, c.describe()
    assert len(o.edges_inside) == len(r.edges_inside)
    assert_honest(c)


def assert_honest(c: Comparison) -> None:
    """``|T - T_ref| <= max(quadrature_error, RTOL T)``."""
    o, r = c.orbit, c.reference
    assert abs(o.period - float(r.period)) <= max(o.quadrature_error, RTOL * float(r.period)), c.describe()


@functools.cache
def other_turning_point(model, turning: float) -> float:
    """The far turning point (rounded to a float) of the orbit at rest at ``turning``."""
    r = reference_orbit(model, turning)
    return float(r.nu_max if r.nu_min == mpmath.mpf(turning) else r.nu_min)


def near_turning_point(r: ReferenceOrbit, target: float):
    """The reference's turning point nearer to ``target``."""
    return min((r.nu_min, r.nu_max), key=lambda t: abs(t - mpmath.mpf(target)))


# -- the reference on its own -----------------------------------------------------------------------


def elliptic_period(model, ref: ReferenceOrbit) -> mpmath.mpf:
    """The period of ``ref``, an orbit of a model with one cubic branch, in closed form.

    A cubic ``p1`` makes ``E - U`` a quartic ``k (x - r1)(x - r2)(x - r3)(x - r4)``;
    between two consecutive real roots (four real) the period is
    ``4 K(m) / sqrt(2 |k| (r3 - r1)(r4 - r2))``, ``m = (r2 - r1)(r4 - r3)/((r3 - r1)(r4 - r2))``;
    with two real roots and a complex pair ``u +- i v`` it is ``4 K(m) / sqrt(2 |k| A B)``,
    ``A, B = |r2 - u - i v|, |r1 - u - i v|``, ``m = ((r2 - r1)^2 - (A - B)^2)/(4 A B)``
    (Byrd & Friedman 256.00, 259.00).
    """
    rm = reference_model(model)
    (branch,) = rm.branches
    with mpmath.workdps(rm.prec_dps):
        antiderivative = [c / (4 - i) for i, c in enumerate(branch.coeffs)] + [mpmath.mpf(0)]
        quartic = [-c / rm.inertia for c in antiderivative[:-1]]
        quartic.append(mpmath.polyval(antiderivative, ref.nu_min) / rm.inertia)
        roots = mpmath.polyroots(quartic, maxsteps=400, extraprec=4 * rm.prec_dps)
        tiny = mpmath.mpf(10) ** -(DPS // 2)
        real = sorted(mpmath.re(z) for z in roots if abs(mpmath.im(z)) < tiny)
        assert min(abs(x - ref.nu_min) for x in real) < REFERENCE_RTOL  # the orbit's own roots are among them
        if len(real) == 4:
            r1, r2, r3, r4 = real
            m = (r2 - r1) * (r4 - r3) / ((r3 - r1) * (r4 - r2))
            return 4 * mpmath.ellipk(m) / mpmath.sqrt(2 * abs(quartic[0]) * (r3 - r1) * (r4 - r2))
        r1, r2 = real
        ((u, v),) = [(mpmath.re(z), mpmath.im(z)) for z in roots if mpmath.im(z) >= tiny]
        A, B = mpmath.sqrt((r2 - u) ** 2 + v**2), mpmath.sqrt((r1 - u) ** 2 + v**2)
        m = ((r2 - r1) ** 2 - (A - B) ** 2) / (4 * A * B)
        return 4 * mpmath.ellipk(m) / mpmath.sqrt(2 * abs(quartic[0]) * A * B)


@pytest.mark.parametrize(
    "nu0, start",
    [
        (0.605, 0.6),
        (0.605, 0.61),
        (0.58, 0.5),
        (0.605, "1e-9 below the separatrix, left"),
        (0.605, "1e-9 below the separatrix, right"),
    ],
)
def test_reference_equals_the_elliptic_closed_form_of_a_quartic_potential(nu0, start):
    """fig. 4's cubic, also within 1e-9 of the separatrix, where granosc is checked below."""
    model = fig4(nu0)
    if isinstance(start, str):
        centre, beyond = SEPARATRIX_CASES["fig4 left well" if start.endswith("left") else "fig4 right well"][1:]
        start = separatrix_start(model, centre, beyond, -1e-9)
    ref = reference_orbit(model, start)
    assert abs(ref.period / elliptic_period(model, ref) - 1) < REFERENCE_RTOL


@settings(max_examples=5, deadline=None, derandomize=True)
@given(
    nu_a=st.floats(0.45, 0.58),
    gap_ab=st.floats(0.01, 0.06),
    gap_bc=st.floats(0.01, 0.08),
    log_c1=st.floats(6.0, 8.0),
    fraction=st.floats(-1.5, 0.95),
)
def test_reference_equals_the_elliptic_closed_form_for_any_cubic(nu_a, gap_ab, gap_bc, log_c1, fraction):
    """A start at rest ``fraction`` of the way from the centre nu_a to the saddle
    (negative: beyond nu_a, up to orbits over the saddle)."""
    nu_b, nu_c = nu_a + gap_ab, nu_a + gap_ab + gap_bc
    model = granosc.Model(granosc.law("cubic", nu_a=nu_a, nu_b=nu_b, nu_c=nu_c, C1=10.0**log_c1), layer(nu_b))
    try:
        ref = reference_orbit(model, nu_a + fraction * (nu_b - nu_a))
    except AnalysisError:
        return  # unbounded: over the saddle and out past nu_c's well
    assert abs(ref.period / elliptic_period(model, ref) - 1) < REFERENCE_RTOL


def test_reference_takes_the_models_numbers_exactly():
    """nu* as the float the model has, the inertia as sympy's, and the exact branch's root
    nu_b = 0.6 (the float) a root of p1 to the working precision."""
    model = fig6()
    rm = reference_model(model)
    assert rm.edges == [mpmath.mpf(nu_star(model))]
    assert rm.inertia == mpmath.mpf(float(model.inertia))
    with mpmath.workdps(rm.prec_dps):
        assert abs(rm.p1(0.6)) < mpmath.mpf(10) ** -(DPS + 5)
        assert min(abs(r - mpmath.mpf(0.6)) for r in rm.roots) < mpmath.mpf(10) ** -(DPS + 5)


def test_reference_gives_the_harmonic_period_of_a_linear_law():
    """Chains alone, steady state above nu*: ``p1 = k (nu - nu0)`` on the orbit,
    whatever its size the period is ``2 pi sqrt(I/k)``, ``k = 3 sqrt 2 nu0 K/(pi d)``."""
    K = 2e5 * mg_per_d(fig6())
    model = granosc.Model(granosc.law("linear_contact", K=K, nu_star=0.55), layer(0.6))
    rm = reference_model(model)
    with mpmath.workdps(rm.prec_dps):
        k = 3 * mpmath.sqrt(2) * mpmath.mpf(0.6) * mpmath.mpf(K) / (mpmath.pi * mpmath.mpf(D))
        harmonic = 2 * mpmath.pi * mpmath.sqrt(rm.inertia / k)
        for start in (0.6001, 0.57):
            ref = reference_orbit(model, start)
            assert abs(ref.amplitude - abs(mpmath.mpf(start) - mpmath.mpf(0.6))) < REFERENCE_RTOL * ref.amplitude
            assert abs(ref.period / harmonic - 1) < REFERENCE_RTOL


REFERENCE_PATHS = {
    "fig6 polynomial": (lambda: fig6(1e7), lambda m: nu_star(m) - 1e-7),
    "kinetic fitted": (kinetic, lambda m: 0.47),
    "hertz fitted past a branch point": (lambda: hertz(1e8, 0.2, 0.600933520587), lambda m: 0.600700140441),
}


@pytest.mark.parametrize("case", list(REFERENCE_PATHS))
def test_reference_paths_agree_with_plain_quadrature(case):
    """The exact integrals of polynomial branches, and the Chebyshev fit of an
    analytic one (in a squared variable where the piece ends on the 3/2 power of
    the Hertz chains), against tanh-sinh quadrature of p1 itself (30 digits, for time)."""
    make, where = REFERENCE_PATHS[case]
    model = make()
    start = where(model)
    fast = reference_orbit(model, start, dps=30)
    slow = reference_orbit(model, start, dps=30, force_quad=True)
    with mpmath.workdps(30):
        assert abs(fast.period / slow.period - 1) < mpmath.mpf(10) ** -27
        assert abs(fast.nu_max - slow.nu_max) < mpmath.mpf(10) ** -28


def test_reference_refuses_what_is_not_a_bounded_orbit():
    model = fig4(0.605)
    with pytest.raises(AnalysisError, match="equilibrium"):
        reference_orbit(model, 0.605)
    with pytest.raises(AnalysisError, match="unbounded"):
        reference_orbit(model, 0.5, -1e4)
    with pytest.raises(AnalysisError, match="outside the physical range"):
        reference_orbit(model, 1.5)
    saddle = reference_model(model).saddles[0]
    with pytest.raises(AnalysisError, match="equilibrium"):
        reference_orbit(model, saddle)
    with pytest.raises(AnalysisError, match="separatrix"):
        with mpmath.workdps(DPS):
            hair = saddle - mpmath.mpf(10) ** -40  # at rest a hair from the saddle (closer than a float can be)
        reference_orbit(model, hair)
    symbolic = granosc.Model(granosc.law("cubic", symbolic=True), layer())
    with pytest.raises(AnalysisError):
        reference_orbit(symbolic, 0.59)


# -- fig. 6 -----------------------------------------------------------------------------------------


def test_the_stiffness_unit_is_the_scenarios():
    assert float(fig6().laws[1].values["K"]) == pytest.approx(2e5 * mg_per_d(fig6()), rel=1e-12)


FIG6_STARTS = ("at rest below nu*", "at rest above nu*", "on nu* moving")


def fig6_start(k_mgd: float, how: str) -> tuple[float, float]:
    """``(nu, rate)``: the scenario's start (at rest 75 % of the way from nu_b to
    nu*), the far end of its orbit (at rest above nu*), or nu* itself with the
    rate of that orbit there."""
    model, start = fig6(k_mgd), granosc.scenario_model("fig6").initial.nu
    if how == "at rest below nu*":
        return start, 0.0
    if how == "at rest above nu*":
        return other_turning_point(model, start), 0.0
    rm = reference_model(model)
    edge = nu_star(model)
    return edge, float(mpmath.sqrt(2 * rm.gap(start, 0, edge)))


@pytest.mark.parametrize("how", FIG6_STARTS)
@pytest.mark.parametrize("k_mgd", K_VALUES, ids=lambda k: f"K={k:g}")
def test_fig6_over_K(path, k_mgd, how):
    nu, rate = fig6_start(k_mgd, how)
    assert_exact(compare(path, fig6(k_mgd), nu, rate))


def near_kink_case(k_mgd: float, offset: float, start_at: str) -> tuple[float, float]:
    """``(start, turning)``: an orbit of fig. 6 with a turning point ``turning = nu* + offset``
    (float), started at rest at that turning point, or at rest at the other one
    (solved by the reference), where granosc must find the near one itself."""
    model = fig6(k_mgd)
    turning = nu_star(model) + offset
    return (turning if start_at == "near" else other_turning_point(model, turning)), turning


NEAR_KINK = [
    pytest.param(k, s * off, at, id=f"K={k:g}-nu*{s * off:+g}-start {at}")
    for k in (1e4, 2e5, 1e7)
    for off in KINK_OFFSETS
    for s in (-1, 1)
    for at in ("far", "near")
]
# The centre sits (nu* - p1_cubic(nu*))/k past nu*: 3.0e-5 at 1e4 mg/d, 1.4e-6 at 2e5, 2.9e-8 at 1e7,
# so below 1e7 mg/d a turning point that close above nu* is the lower one; at 1e9 mg/d (2.9e-10)
# the upper turning point is 1e-9 past nu*.
NEAR_KINK += [pytest.param(1e9, 1e-9, at, id=f"K=1e+09-nu*+1e-09-start {at}") for at in ("far", "near")]


@pytest.mark.parametrize("k_mgd, offset, start_at", NEAR_KINK)
def test_fig6_turning_point_close_to_the_kink(path, k_mgd, offset, start_at):
    """A turning point 1e-5 to 1e-9 below or above nu*: the piece between it and
    the kink is that short (below), or the orbit just misses the kink (above)."""
    model = fig6(k_mgd)
    start, turning = near_kink_case(k_mgd, offset, start_at)
    c = compare(path, model, start)
    t = near_turning_point(c.reference, turning)
    assert abs(t - mpmath.mpf(nu_star(model))) == pytest.approx(abs(offset), rel=1e-4)  # the case is what it says
    if k_mgd == 1e9:
        assert t == c.reference.nu_max  # the upper turning point
    assert_exact(c)


# -- fig. 4 -------------------------------------------------------------------------------------------


@pytest.mark.parametrize("perturbation", [-0.001, 0.001], ids=["-0.001", "+0.001"])
@pytest.mark.parametrize("nu0", [0.580, 0.605, 0.620], ids=lambda v: f"nu0={v:g}")
def test_fig4_steady_states_and_perturbations(path, nu0, perturbation):
    """The paper's experiment: small perturbations at rest about three steady states."""
    assert_exact(compare(path, fig4(nu0), nu0 + perturbation))


def test_fig4_large_orbit_in_the_random_branch_well(path):
    assert_exact(compare(path, fig4(0.605), 0.55))


# -- chains of the full Hertz law ----------------------------------------------------------------------


HERTZ_CASES = {
    "G = 1e8 Pa, start of fig. 6": ((1e8, 0.2, 0.600933520587), 0.600700140441),
    "G = 44 GPa (quartz), nu* = 0.6009": ((44e9, 0.08, 0.6009), 0.6007),
    "G = 1e8 Pa, turning point 1e-9 below nu*": ((1e8, 0.2, 0.600933520587), "kink-1e-9"),
}


@pytest.mark.parametrize("case", list(HERTZ_CASES))
def test_hertz_chains(path, case):
    law, start = HERTZ_CASES[case]
    model = hertz(*law)
    if start == "kink-1e-9":
        start = other_turning_point(model, nu_star(model) - 1e-9)
    assert_exact(compare(path, model, start))


# -- a non-polynomial branch law --------------------------------------------------------------------------


@pytest.mark.parametrize("start", [0.47, "kink-1e-9"])
def test_kinetic_theory_across_its_kink(path, start):
    """``kinetic_random`` is rational in nu with Torquato's kink at 0.49 (no polynomial branch)."""
    model = kinetic()
    if start == "kink-1e-9":
        start = other_turning_point(model, 0.49 - 1e-9)
    c = compare(path, model, start)
    assert c.reference.edges_inside == (mpmath.mpf(0.49),)
    assert_exact(c)


# -- random cubics ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("which", PATHS)
@settings(max_examples=6, deadline=None, derandomize=True)
@given(
    nu_a=st.floats(0.45, 0.58),
    gap_ab=st.floats(0.01, 0.06),
    gap_bc=st.floats(0.01, 0.08),
    log_c1=st.floats(6.0, 8.0),
    well=st.sampled_from(["a", "c"]),
    fraction=st.floats(0.05, 0.9),
)
def test_random_cubics(which, nu_a, gap_ab, gap_bc, log_c1, well, fraction):
    """Any cubic with its steady state on the middle root: a start at rest between a
    centre and the saddle, ``fraction`` of the way to the saddle."""
    nu_b, nu_c = nu_a + gap_ab, nu_a + gap_ab + gap_bc
    model = granosc.Model(granosc.law("cubic", nu_a=nu_a, nu_b=nu_b, nu_c=nu_c, C1=10.0**log_c1), layer(nu_b))
    centre = nu_a if well == "a" else nu_c
    assert_exact(compare(which, model, centre + fraction * (nu_b - centre)))


# -- near a separatrix ---------------------------------------------------------------------------------------


def separatrix_start(model, well_centre: float, beyond: float, gap: float) -> float:
    """A start at rest on the far side of the well about ``well_centre`` (towards
    ``beyond``, with no critical point or edge between) whose energy is the
    saddle's plus ``gap`` times the well's depth (``gap < 0``: inside the
    well, turning just short of the saddle; ``gap > 0``: over it)."""
    rm = reference_model(model)
    with mpmath.workdps(rm.prec_dps):
        centre = min(rm.roots, key=lambda r: abs(r - mpmath.mpf(well_centre)))
        saddle = min(rm.saddles, key=lambda s: abs(s - centre))
        depth = rm.potential(saddle) - rm.potential(centre)
        return float(rm.level_point(centre, depth * (1 + gap), beyond))


def separatrix_distance(model, r: ReferenceOrbit, well_centre: float) -> mpmath.mpf:
    """``(E - U(saddle)) / depth`` of the reference orbit."""
    rm = reference_model(model)
    with mpmath.workdps(rm.prec_dps):
        centre = min(rm.roots, key=lambda x: abs(x - mpmath.mpf(well_centre)))
        saddle = min(rm.saddles, key=lambda s: abs(s - centre))
        return (r.energy - rm.potential(saddle)) / (rm.potential(saddle) - rm.potential(centre))


SEPARATRIX_CASES = {
    # name: (model, centre of the well started in, a point beyond its far side)
    "fig6 chain well": (lambda: fig6(), 0.600935, 0.7),
    "fig6 random-branch well": (lambda: fig6(), 0.566, 0.45),
    "fig4 left well": (lambda: fig4(0.605), 0.5917, 0.5),
    "fig4 right well": (lambda: fig4(0.605), 0.6603, 0.75),
}


@pytest.mark.parametrize("side", [-1, 1], ids=["inside", "over"])
@pytest.mark.parametrize("gap", SEPARATRIX_GAPS, ids=lambda g: f"{g:g}")
@pytest.mark.parametrize("case", list(SEPARATRIX_CASES))
def test_near_the_separatrix_flagged_and_right_or_refused(path, case, gap, side):
    """Within ``gap`` (relative to the well's depth) of the separatrix energy, below
    it (turning just short of the saddle) or above (passing over it): granosc must
    flag the orbit ``near_separatrix`` and be right to its claimed error, or refuse
    (an AnalysisError, or kind separatrix with infinite period): never a plain number."""
    make, centre, beyond = SEPARATRIX_CASES[case]
    model = make()
    start = separatrix_start(model, centre, beyond, side * gap)
    ref = reference(model, start)
    assert abs(separatrix_distance(model, ref, centre) - side * gap) < 0.01 * gap  # the case is what it says
    try:
        o = scalar_orbit(path, model, start)
    except AnalysisError:
        return  # refused
    if str(o.kind) == "separatrix":
        assert o.near_separatrix and math.isinf(o.period)
        return
    assert str(o.kind) == "periodic"
    assert o.near_separatrix, f"not flagged: {o}"
    c = Comparison(
        orbit=o, reference=ref, period=relative(o.period, ref.period), amplitude=relative(o.amplitude, ref.amplitude)
    )
    assert abs(o.period - float(ref.period)) <= o.quadrature_error, c.describe()
    assert c.amplitude <= RTOL, c.describe()


def test_orbit_of_refuses_a_turning_point_within_rounding_of_a_saddle():
    """1e-9 of the well's depth below the separatrix, the turning point by fig. 4's saddle
    is only known to the rounding of ``E - U`` over ``|U'|`` there, more than 1e-12 of
    the amplitude: the scalar path refuses it with the engine's message; at 1e-6 it
    answers (and is right, above)."""
    make, centre, beyond = SEPARATRIX_CASES["fig4 left well"]
    model = make()
    problem = OrbitProblem.of_model(model)
    with pytest.raises(AnalysisError, match="turns within rounding of a saddle"):
        orbit_of(problem, separatrix_start(model, centre, beyond, -1e-9))
    assert orbit_of(problem, separatrix_start(model, centre, beyond, -1e-6)).near_separatrix
