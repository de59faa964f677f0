"""Relations asked for by role, not by the name a plugin gave them.

The framework holds no physics, so it never names a plugin's relation
(``particle_mass``, ``hertz_stiffness``).  Where it needs a formula it states
the *role*: the symbol of what it computes, its SI unit and the inputs it must
take.  :func:`relation_for` finds the one registered relation that fits;
where a file may choose (``[booming] stiffness = "<relation>"``),
:func:`check_role` checks the relation it names.

This needs no new field on :class:`~granosc.Relation` and no new hook: a
relation declares what it computes (``quantity``, ``unit``) and from what
(``parameters``) already, and that is what fitting a role means.  A second
plugin giving the same role makes the lookup ambiguous; the error names the
candidates and, where there is one, the key that picks one.

Roles used by granosc:

* :data:`GRAIN_MASS`: ``m`` (kg) from ``rho_s`` and ``d``, the ``m`` of the
  reduced units (``mg/d``, ``mg``, ``mg/d^2``);
* :data:`CONTACT_STIFFNESS`: ``K`` (N/m) from the grain material ``G``,
  ``psi`` and the contacts per particle ``k`` (``granosc booming``).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import ParameterError, UnknownNameError
from ..laws import Relation
from ..units import ReducedUnits

if TYPE_CHECKING:
    from ..plugin import Registry

__all__ = ["Role", "GRAIN_MASS", "CONTACT_STIFFNESS", "relation_for", "check_role", "reduced_units"]


@dataclass(frozen=True)
class Role:
    """What granosc asks a relation to compute.

    Attributes
    ----------
    what : str
        The role in words, for messages (``"the mass of one grain"``).
    quantity : str
        The symbol of the result, as :attr:`Relation.quantity` (``"m"``).
    unit : str
        Its SI unit, as :attr:`Relation.unit` (``"kg"``).
    inputs : tuple of str
        Parameters the relation must take (it may take more, with defaults
        or from the layer).
    """

    what: str
    quantity: str
    unit: str
    inputs: tuple[str, ...]

    def fits(self, rel: Relation) -> bool:
        """Whether ``rel`` computes this role's quantity, in its unit, from (at least) its inputs."""
        return rel.quantity == self.quantity and rel.unit == self.unit and set(self.inputs) <= set(rel.parameter_names)

    def text(self) -> str:
        """``"the mass of one grain (m in kg from rho_s, d)"``, for messages."""
        return f"{self.what} ({self.quantity} in {self.unit} from {', '.join(self.inputs)})"


#: ``m`` (kg) of one grain from its density ``rho_s`` (kg/m^3) and diameter ``d`` (m).
GRAIN_MASS = Role("the mass of one grain", "m", "kg", ("rho_s", "d"))
#: Contact stiffness ``K`` (N/m) from the shear modulus ``G`` (Pa), Poisson
#: ratio ``psi`` and contacts per particle ``k`` of the grains.
CONTACT_STIFFNESS = Role("a contact stiffness from the grain material", "K", "N/m", ("G", "psi", "k"))


def relation_for(registry: Registry, role: Role, choose: str = "") -> Relation:
    """The one relation of ``registry`` that fits ``role``.

    Parameters
    ----------
    choose : str
        How the user can pick one when several fit (``'name one with
        [booming] stiffness = "<relation>"'``), appended to that error.

    Raises
    ------
    UnknownNameError
        When none fits, or several do (the message names them).
    """
    fits = [rel for rel in registry.relations() if role.fits(rel)]
    if not fits:
        raise UnknownNameError(f"no registered relation gives {role.text()}")
    if len(fits) > 1:
        names = ", ".join(rel.name for rel in fits)
        raise UnknownNameError(f"several relations give {role.text()}: {names}" + (f"; {choose}" if choose else ""))
    return fits[0]


def check_role(rel: Relation, role: Role) -> Relation:
    """``rel`` if it fits ``role``; else :class:`UnknownNameError` saying what it gives instead."""
    if not role.fits(rel):
        raise UnknownNameError(
            f"relation {rel.name!r} gives {rel.quantity} in {rel.unit} from "
            f"{', '.join(rel.parameter_names)}; expected {role.text()}"
        )
    return rel


def reduced_units(registry: Registry, *, d: float, g: float, rho_s: float) -> ReducedUnits:
    """The reduced units of grains of diameter ``d`` (m) and density ``rho_s``
    (kg/m^3) under gravity ``g`` (m/s^2), the mass ``m`` (kg) from the
    :data:`GRAIN_MASS` relation."""
    mass = float(relation_for(registry, GRAIN_MASS).evaluate(rho_s=rho_s, d=d))
    units = ReducedUnits(d=d, g=g, m=mass)
    # grains so small (or light, or heavy) that a reduced unit underflows to 0 or overflows would turn
    # "2e5 mg/d" into K = 0 and blame K; the grains are named instead
    for unit in ("d", "mg", "mg/d", "mg/d^2", "sqrt(d/g)", "sqrt(g/d)", "gd"):  # one of each size
        try:
            size = units.factor(unit)
        except ParameterError:
            size = math.inf
        if not (math.isfinite(size) and size >= sys.float_info.min):
            raise ParameterError(
                f"d = {d:.6g} m, rho_s = {rho_s:.6g} kg/m^3, g = {g:.6g} m/s^2 give a grain mass m = {mass:.6g} kg "
                f"and a reduced unit {unit} = {size:.6g} (SI) that a float cannot hold; expected grains of a "
                f"physical size"
            )
    return units
