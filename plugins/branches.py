"""Branch laws: the random and ordered collisional states of hard spheres.

Each is ``p = rho_s T0 nu Z(nu)`` (``Z`` the compressibility factor), defined
up to the packing where it diverges (its domain says so):

``kinetic_random``
    the random collisional branch of kinetic theory (Jenkins & Berzi):
    ``p = rho_s T0 f1``, ``f1 = 4 nu G F``, ``G = nu g0``, ``F = (1+e)/2 + 1/(4G)``,
    with Torquato's radial distribution function ``g0 = (2 - nu)/(2 (1 - nu)^3)``
    below 0.49 and ``g0(0.49) (nu_rcp - 0.49)/(nu_rcp - nu)`` above (diverges at
    random close packing ``nu_rcp``);
``crystal_young_alder``
    the ordered (crystal) branch, Young & Alder (1979):
    ``Z = 3/alpha + 2.566 + 0.55 alpha - 1.19 alpha^2 + 5.95 alpha^3``,
    ``alpha = nu_cp/nu - 1`` (diverges at close packing ``nu_cp = pi/(3 sqrt 2)``);
``free_volume``
    the classical free-volume (cell) theory of the crystal,
    ``Z = 1/(1 - (nu/nu_cp)^(1/3))``;
``free_volume_limit``
    its close-packing asymptote, ``Z = 3/(1 - nu/nu_cp)`` (also Young & Alder's
    leading term);
``carnahan_starling``
    the dilute-to-dense hard-sphere fluid, ``Z = (1 + nu + nu^2 - nu^3)/(1 - nu)^3``.

Hard-sphere freezing and melting are at ``nu = 0.494`` and ``0.545``.
"""

from __future__ import annotations

import sympy as sp

from granosc import Domain, LawSpec, Parameter, hookimpl
from granosc.symbols import T0, nu, rho_s

from .kinetic import RESTITUTION

#: Torquato's switch from the Carnahan-Starling-like form to the divergent one.
TORQUATO_SWITCH = sp.Rational(49, 100)

NU_RCP = Parameter(
    "nu_rcp", "1", "random close packing, where the random branch diverges", default=0.636, lower=0.55, upper=0.66
)
NU_CP = Parameter(
    "nu_cp",
    "1",
    "close packing of the crystal, pi/(3 sqrt 2) for spheres",
    default=float(sp.pi / (3 * sp.sqrt(2))),
    lower=0.6,
    upper=0.75,
)


def torquato_g0(nu_rcp, x=nu):
    """Torquato's radial distribution function at contact (piecewise at 0.49)."""
    s = TORQUATO_SWITCH
    dense = (2 - s) / (2 * (1 - s) ** 3) * (nu_rcp - s) / (nu_rcp - x)
    return sp.Piecewise(((2 - x) / (2 * (1 - x) ** 3), x < s), (dense, True))


def kinetic_f1(e, nu_rcp, x=nu):
    """``f1 = 4 nu G F = p/(rho_s T)`` of the random branch, dimensionless."""
    G = x * torquato_g0(nu_rcp, x)
    return 4 * x * G * ((1 + e) / 2 + 1 / (4 * G))


def young_alder_z(nu_cp, x=nu):
    """Young & Alder's compressibility factor of the hard-sphere crystal."""
    alpha = nu_cp / x - 1
    return (
        3 / alpha
        + sp.Float("2.566")
        + sp.Float("0.55") * alpha
        - sp.Float("1.19") * alpha**2
        + sp.Float("5.95") * alpha**3
    )


def free_volume_z(nu_cp, x=nu):
    """Classical free-volume (cell) compressibility ``1/(1 - (nu/nu_cp)^(1/3))``: each sphere
    free to move in the cell its neighbours leave it, of size ``d ((nu_cp/nu)^(1/3) - 1)``."""
    return 1 / (1 - (x / nu_cp) ** sp.Rational(1, 3))


def free_volume_limit_z(nu_cp, x=nu):
    """The close-packing asymptote of the free-volume compressibility, ``3/(1 - nu/nu_cp)``
    (``(nu/nu_cp)^(1/3) ~ 1 - (1 - nu/nu_cp)/3`` there)."""
    return 3 / (1 - x / nu_cp)


def carnahan_starling_z(x=nu):
    """Carnahan-Starling compressibility of the hard-sphere fluid."""
    return (1 + x + x**2 - x**3) / (1 - x) ** 3


def _crystal(name, summary, z, reference):
    """An ordered-branch law ``rho_s T0 nu Z(nu)`` diverging at close packing ``nu_cp``."""
    return LawSpec(
        name=name,
        summary=summary,
        parameters=(NU_CP,),
        pressure=lambda nu_cp: rho_s * T0 * nu * z(nu_cp),
        domain=lambda nu_cp: Domain(upper=nu_cp, outside="undefined"),
        role="collisional",
        reference=reference,
    )


LAWS = (
    LawSpec(
        name="kinetic_random",
        summary="random collisional branch of kinetic theory (Jenkins & Berzi), Torquato g0",
        parameters=(RESTITUTION, NU_RCP),
        pressure=lambda e, nu_rcp: rho_s * T0 * kinetic_f1(e, nu_rcp),
        domain=lambda e, nu_rcp: Domain(upper=nu_rcp, outside="undefined"),
        role="collisional",
        reference="Jenkins & Berzi; Torquato (1995)",
    ),
    _crystal(
        "crystal_young_alder",
        "ordered (crystal) collisional branch of hard spheres, Young & Alder (1979)",
        young_alder_z,
        "Young & Alder, J. Chem. Phys. 70 (1979)",
    ),
    _crystal(
        "free_volume",
        "classical free-volume (cell) theory of the hard-sphere crystal",
        free_volume_z,
        "free-volume (cell) theory: Kirkwood (1950); Salsburg & Wood (1962)",
    ),
    _crystal(
        "free_volume_limit",
        "close-packing limit of the free-volume law, 3/(1 - nu/nu_cp)",
        free_volume_limit_z,
        "the free-volume law's asymptote at close packing (Salsburg & Wood 1962)",
    ),
    LawSpec(
        name="carnahan_starling",
        summary="hard-sphere fluid, Carnahan-Starling equation of state",
        parameters=(),
        pressure=lambda: rho_s * T0 * nu * carnahan_starling_z(),
        role="collisional",
        reference="Carnahan & Starling, J. Chem. Phys. 51 (1969)",
    ),
)


@hookimpl
def granosc_register_laws(register):
    for law in LAWS:
        register(law)
