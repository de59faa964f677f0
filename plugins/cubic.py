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
    constant is irrelevant, since the model subtracts ``p(nu0)``.
"""

from __future__ import annotations

import sympy as sp

from granosc import Construction, LawSpec, Parameter, hookimpl
from granosc.symbols import T0, nu, rho_s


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
            pressure=lambda nu_a, nu_c, s_a, s_c: cubic_pressure(nu_a, middle_root(nu_a, nu_c, s_a, s_c), nu_c,
                                                                 _from_slopes(nu_a, nu_c, s_a, s_c)["C1"]),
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
    ),
    role="collisional",
    reference="Tan, Richard & Jenkins eq. 4",
)


@hookimpl
def granosc_register_laws(register):
    register(LAW)
