"""The collisional law: a van-der-Waals-like cubic (paper eq. 4).

    p / (rho_s T0) = C1 (nu - nu_a)(nu - nu_b)(nu - nu_c),   nu_a < nu_b < nu_c

joins the random collisional branch (stable root ``nu_a``) to the ordered one
(stable root ``nu_c``) through an unstable root ``nu_b``.  Three ways to state
it (constructions):

``roots``
    the three roots and ``C1`` (the curve is ``p - p0`` when ``nu0`` is one of
    the roots);
``slopes``
    the paper's construction: the outer roots and the slopes ``s_a``, ``s_c``
    of ``p/(rho_s T0)`` there, from which
    ``nu_b = (s_a nu_c + s_c nu_a)/(s_a + s_c)`` and
    ``C1 = s_a/((nu_a - nu_b)(nu_a - nu_c))``;
``spinodals``
    one global curve by its local maximum ``nu_max`` and local minimum
    ``nu_min`` (the spinodal points) and ``C1``; its equilibria follow from
    the level ``p(nu0)`` as ``nu0`` moves (paper fig. 3).  Its additive
    constant is irrelevant, since the model subtracts ``p(nu0)``;
``calibrated``
    the three roots, with ``C1`` from the adopted default of
    docs/physics-notes.md: the slope at ``nu_a`` is the random
    (kinetic-theory) branch's relative slope there, calibrated to the steady
    level at mid-depth, ``s_a = (p0/(rho_s T0)) d ln f1/d nu (nu_a)``;
``branches``
    the paper's construction made predictive: ``nu_a`` on the random branch
    (``kinetic_random``), ``nu_c`` on the ordered one
    (``crystal_young_alder``), both slopes calibrated the same way, and
    ``nu_b``, ``C1`` derived from them.
"""

from __future__ import annotations

import functools
import os
import time

import sympy as sp

import granosc
from granosc import Construction, LawSpec, Parameter, cache, hookimpl
from granosc.symbols import T0, nu, p0, rho_s

from .branches import NU_CP, NU_RCP, kinetic_f1, young_alder_z
from .kinetic import RESTITUTION

#: When this module's code was read (ns): a slope is not stored in the on-disk cache when this file
#: changed since (its code may no longer be the code that computed it; see granosc.cache.write).
_LOADED_NS = time.time_ns()
_SOURCE = os.path.abspath(__file__)

SLOPE_CACHE = "cubic_slopes"
"""The on-disk cache (:mod:`granosc.cache`) namespace of :func:`calibrated_slope`, and of what the
``branches`` construction derives from symbolic slopes (see :func:`_on_disk`)."""

#: Stands for the branch's volume fraction in a slope's key (the derivative itself is taken in a Dummy).
_KEY_X = sp.Symbol("x", positive=True)


def _fraction(name, description):
    return Parameter(name, "1", description, lower=0.0, upper=1.0)


NU_A = _fraction("nu_a", "stable root on the random collisional branch")
NU_B = _fraction("nu_b", "unstable root between the branches")
NU_C = _fraction("nu_c", "stable root on the ordered collisional branch")
C1 = Parameter("C1", "1", "amplitude of the cubic p/(rho_s T0)", lower=0.0)
S_A = Parameter("s_a", "1", "slope d(p/(rho_s T0))/d nu at nu_a", lower=0.0)
S_C = Parameter("s_c", "1", "slope d(p/(rho_s T0))/d nu at nu_c", lower=0.0)
NU_MAX = _fraction("nu_max", "local maximum of the curve (spinodal on the random side)")
NU_MIN = _fraction("nu_min", "local minimum of the curve (spinodal on the ordered side)")


def cubic_pressure(nu_a, nu_b, nu_c, C1):
    """``rho_s T0 C1 (nu - nu_a)(nu - nu_b)(nu - nu_c)``, Pa."""
    return rho_s * T0 * C1 * (nu - nu_a) * (nu - nu_b) * (nu - nu_c)


def _derived_pressure(nu_a, nu_b, nu_c, C1):
    """:func:`cubic_pressure` of roots and an amplitude derived from calibrated slopes; with symbolic
    ones (as registration builds them: 0.02-0.04 s of sympy's arithmetic on the slopes) kept on disk
    (:func:`_on_disk`), keyed by its inputs and the symbols it multiplies them by."""
    if any(getattr(v, "free_symbols", None) for v in (nu_a, nu_b, nu_c, C1)):
        return _on_disk(
            "cubic_pressure",
            lambda: (nu_a, nu_b, nu_c, C1, rho_s * T0, nu),
            lambda: (cubic_pressure(nu_a, nu_b, nu_c, C1),),
        )[0]
    return cubic_pressure(nu_a, nu_b, nu_c, C1)


def middle_root(nu_a, nu_c, s_a, s_c):
    """``nu_b`` of the cubic with outer roots ``nu_a``, ``nu_c`` and slopes ``s_a``, ``s_c`` there."""
    return (s_a * nu_c + s_c * nu_a) / (s_a + s_c)


def amplitude(nu_a, nu_b, nu_c, s_a):
    """``C1`` of the cubic with roots ``nu_a < nu_b < nu_c`` and slope ``s_a`` at ``nu_a``."""
    return s_a / ((nu_a - nu_b) * (nu_a - nu_c))


def _from_slopes(nu_a, nu_c, s_a, s_c):
    nu_b = middle_root(nu_a, nu_c, s_a, s_c)
    return {"nu_b": nu_b, "C1": amplitude(nu_a, nu_b, nu_c, s_a)}


def spinodal_pressure(nu_max, nu_min, C1):
    """A cubic with slope ``3 rho_s T0 C1 (nu - nu_max)(nu - nu_min)``, Pa (zero at nu = 0)."""
    return rho_s * T0 * C1 * (nu**3 - sp.Rational(3, 2) * (nu_max + nu_min) * nu**2 + 3 * nu_max * nu_min * nu)


def calibrated_slope(branch, at):
    """``(p0/(rho_s T0)) d ln(branch)/d nu`` at ``nu = at``: a branch law's
    relative slope, scaled to the steady level (``p0`` at mid-depth by default).

    The derivative costs 0.02-0.08 s of sympy (a symbolic ``at``, as every
    registration asks for, the most), so the slope is kept in granosc's
    on-disk cache (:func:`_on_disk`), keyed by the branch's formula, ``at``
    and the scale ``p0/(rho_s T0)``."""

    def slope():
        x = sp.Dummy("x", positive=True)
        f = branch(x)
        return (p0 / (rho_s * T0) * (sp.diff(f, x) / f).subs(x, at),)

    return _on_disk("calibrated_slope", lambda: (branch(_KEY_X), at, p0 / (rho_s * T0)), slope)[0]


def _on_disk(what, inputs, compute):
    """``compute()``, a tuple of sympy expressions, kept in granosc's on-disk
    cache (:mod:`granosc.cache`, namespace :data:`SLOPE_CACHE`).

    The key is ``what``, the exact trees of ``inputs()`` (as
    :func:`granosc.cache.expression_key` digests them), granosc's and sympy's
    versions and this file's content: another input or this code changed is
    a miss, computed again; an entry that does not rebuild is computed again
    and replaced.  When the cache is off (``GRANOSC_NO_CACHE``, also a value
    neither on nor off: the commands that read it say so) or an input has no
    exact key, or fails to build, it is computed (and any error raised) as
    without a cache."""
    try:
        material = None
        if cache.enabled():
            material = {
                "what": what,
                "inputs": [cache.expression_key(v) for v in inputs()],
                "granosc": granosc.__version__,
                "sympy": sp.__version__,
            }
    except Exception:  # a ConfigError, a branch that fails to build, an input with no exact key: no cache
        material = None
    if material is not None:
        texts = cache.read(SLOPE_CACHE, material)
        if isinstance(texts, list) and all(isinstance(t, str) for t in texts):
            try:
                return tuple(cache.expression_from_text(t) for t in texts)
            except ValueError:  # an entry that does not rebuild: computed again, and replaced
                pass
    values = compute()
    if material is not None:
        try:
            texts = [cache.expression_text(v) for v in values]
        except TypeError:  # one would not rebuild exactly: not stored
            return values
        cache.write(SLOPE_CACHE, material, texts, files=[(_SOURCE, True)], since=_LOADED_NS)
    return values


@functools.lru_cache(maxsize=64, typed=True)  # typed: e = 1 and e = 1.0 give an exact and a float slope
def random_slope(nu_a, e, nu_rcp):
    """The calibrated slope of ``kinetic_random`` at ``nu_a`` (cached: each
    construction's pressure and derived values ask for it again with the same
    arguments, and the derivative costs a tenth of a second)."""
    return calibrated_slope(lambda x: kinetic_f1(e, nu_rcp, x), nu_a)


@functools.lru_cache(maxsize=64, typed=True)
def ordered_slope(nu_c, nu_cp):
    """The calibrated slope of ``crystal_young_alder`` at ``nu_c`` (cached, as :func:`random_slope`)."""
    return calibrated_slope(lambda x: x * young_alder_z(nu_cp, x), nu_c)


def _calibrated(nu_a, nu_b, nu_c, e, nu_rcp):
    s_a, C1 = _calibrated_values(nu_a, nu_b, nu_c, e, nu_rcp)
    return {"s_a": s_a, "C1": C1}


@functools.lru_cache(maxsize=64, typed=True)
def _calibrated_values(nu_a, nu_b, nu_c, e, nu_rcp):
    """``s_a``, ``C1`` of the ``calibrated`` construction (cached: its pressure and its derived values ask)."""
    s_a = random_slope(nu_a, e, nu_rcp)
    return s_a, amplitude(nu_a, nu_b, nu_c, s_a)


def _from_branches(nu_a, nu_c, e, nu_rcp, nu_cp):
    s_a, s_c, nu_b, C1 = _branches_values(nu_a, nu_c, e, nu_rcp, nu_cp)
    return {"s_a": s_a, "s_c": s_c, "nu_b": nu_b, "C1": C1}


@functools.lru_cache(maxsize=64, typed=True)
def _branches_values(nu_a, nu_c, e, nu_rcp, nu_cp):
    """``s_a``, ``s_c``, ``nu_b``, ``C1`` of the ``branches`` construction (cached: its pressure asks twice,
    its derived values once; with symbolic values, as registration asks, the arithmetic on the slopes is
    0.03-0.05 s of sympy, and ``nu_b``, ``C1`` are kept on disk too)."""
    s_a, s_c = random_slope(nu_a, e, nu_rcp), ordered_slope(nu_c, nu_cp)

    def derived():
        nu_b = middle_root(nu_a, nu_c, s_a, s_c)
        return nu_b, amplitude(nu_a, nu_b, nu_c, s_a)

    if any(getattr(v, "free_symbols", None) for v in (nu_a, nu_c, s_a, s_c)):  # as registration asks: kept
        return (s_a, s_c, *_on_disk("branches_derived", lambda: (nu_a, nu_c, s_a, s_c), derived))
    return (s_a, s_c, *derived())  # numbers: quicker computed than read


LAW = LawSpec(
    name="cubic",
    summary="van-der-Waals-like cubic joining the random and ordered collisional branches",
    constructions=(
        Construction(
            name="roots",
            parameters=(NU_A, NU_B, NU_C, C1),
            pressure=cubic_pressure,
            ordered=("nu_a", "nu_b", "nu_c"),
            description="the three equilibria nu_a < nu_b < nu_c and the amplitude C1",
        ),
        Construction(
            name="slopes",
            parameters=(NU_A, NU_C, S_A, S_C),
            pressure=lambda nu_a, nu_c, s_a, s_c: cubic_pressure(
                nu_a, middle_root(nu_a, nu_c, s_a, s_c), nu_c, _from_slopes(nu_a, nu_c, s_a, s_c)["C1"]
            ),
            derived=_from_slopes,
            ordered=("nu_a", "nu_c"),
            description="the outer equilibria nu_a < nu_c and the slopes s_a, s_c of p/(rho_s T0) there (paper)",
        ),
        Construction(
            name="spinodals",
            parameters=(NU_MAX, NU_MIN, C1),
            pressure=spinodal_pressure,
            ordered=("nu_max", "nu_min"),
            description="one global curve by its local maximum nu_max < local minimum nu_min and C1",
        ),
        Construction(
            name="calibrated",
            parameters=(NU_A, NU_B, NU_C, RESTITUTION, NU_RCP),
            pressure=lambda nu_a, nu_b, nu_c, e, nu_rcp: _derived_pressure(
                nu_a, nu_b, nu_c, _calibrated_values(nu_a, nu_b, nu_c, e, nu_rcp)[1]
            ),
            derived=_calibrated,
            ordered=("nu_a", "nu_b", "nu_c"),
            description="the three roots; C1 from the kinetic-theory slope at nu_a calibrated to p0 (adopted default)",
        ),
        Construction(
            name="branches",
            parameters=(NU_A, NU_C, RESTITUTION, NU_RCP, NU_CP),
            pressure=lambda nu_a, nu_c, e, nu_rcp, nu_cp: _derived_pressure(
                nu_a,
                _branches_values(nu_a, nu_c, e, nu_rcp, nu_cp)[2],
                nu_c,
                _branches_values(nu_a, nu_c, e, nu_rcp, nu_cp)[3],
            ),
            derived=_from_branches,
            ordered=("nu_a", "nu_c"),
            description="nu_a on kinetic_random, nu_c on crystal_young_alder; nu_b and C1 from their calibrated slopes",
        ),
    ),
    role="collisional",
    reference="Tan, Richard & Jenkins eq. 4",
)


@hookimpl
def granosc_register_laws(register):
    register(LAW)
