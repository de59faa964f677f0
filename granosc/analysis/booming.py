"""The paper's conclusion as a computation: can bulk grain stiffness boom?

From the grains' material (``G``, ``psi``, ``contacts``) and the flow, the
contact stiffness at the steady pressure, in ``mg/d``; the chain-regime
frequency it gives, that of small oscillations about the equilibrium the
chains create (the contact-branch centre of the model's linear chain law);
and the stiffness that would put that frequency in the booming band, by root
finding on ``K``.  The orbit frequency from ``[initial]`` is reported beside
it.

No formula is named here (the framework holds no physics): the stiffness is
the relation the ``[booming]`` table chose (``BoomingSettings.stiffness``: its
``stiffness`` key, or the one relation giving a contact stiffness from the
grain material, :data:`granosc.io.roles.CONTACT_STIFFNESS`; the shipped one
is Hertz contact), and ``p0``, when the model does not hold it, comes from
the relation that provides ``p0`` (``registry.provider("p0")``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy import optimize

from ..errors import ParameterError
from ..io import roles
from ..model.layer import LAYER_PARAMETERS
from ..plugin import default_registry
from .orbits import orbit
from .results import jsonable

__all__ = ["Booming", "booming"]


@dataclass(frozen=True)
class Booming:
    """Hertz stiffness, the frequencies it gives, and the stiffness the band needs.

    Stiffnesses in N/m with their values in ``mg/d``; frequencies in Hz.
    Made by :func:`booming`.

    Parameters
    ----------
    chain_law : str
        The label of the chain law whose ``K`` is varied.
    p0 : float
        The steady pressure the Hertz stiffness is taken at, Pa.
    hertz_stiffness, hertz_stiffness_mg_d : float
        The contact stiffness of the grain material (Hertz), N/m and mg/d.
    chain_frequency_hz : float
        The linear frequency of the chain-branch centre with that stiffness, Hz.
    orbit_frequency_hz : float or None
        The frequency of the orbit from ``[initial]`` with it, Hz (``None``
        without ``[initial]`` or for an orbit that is not periodic).
    band_hz : (float, float)
        The booming band, Hz.
    needed_stiffness, needed_stiffness_mg_d : (float, float)
        The stiffnesses whose chain frequency is each end of the band, N/m and mg/d.
    target_hz, target_stiffness_mg_d : float
        The band's geometric mean (Hz) and the stiffness that gives it (mg/d).
    target_check_hz : float
        That stiffness's frequency by the full analysis, Hz (equals ``target_hz``).

    Examples
    --------
    >>> b = Booming("linear_contact", 119.0, 6.49e4, 2.98e7, 2216.0, 28.0, (70.0, 110.0), (65.5, 160.7),
    ...             (3.01e4, 7.38e4), 87.7, 4.71e4, 87.7)
    >>> b.in_band, b.needed_stiffness_mg_d
    (False, (30100.0, 73800.0))
    """

    chain_law: str
    p0: float
    hertz_stiffness: float
    hertz_stiffness_mg_d: float
    chain_frequency_hz: float
    orbit_frequency_hz: float | None
    band_hz: tuple[float, float]
    needed_stiffness: tuple[float, float]
    needed_stiffness_mg_d: tuple[float, float]
    target_hz: float
    target_stiffness_mg_d: float
    target_check_hz: float

    @property
    def in_band(self) -> bool:
        """Whether the Hertz stiffness's chain frequency lies in the band.

        Examples
        --------
        >>> Booming("c", 119.0, 1.0, 1.0, 90.0, None, (70.0, 110.0), (1.0, 2.0), (1.0, 2.0), 88.0, 1.5, 88.0).in_band
        True
        """
        return self.band_hz[0] <= self.chain_frequency_hz <= self.band_hz[1]

    def to_dict(self) -> dict:
        """Every field as plain data for JSON, with ``in_band``.

        Examples
        --------
        >>> b = Booming("c", 119.0, 1.0, 1.0, 90.0, None, (70.0, 110.0), (1.0, 2.0), (1.0, 2.0), 88.0, 1.5, 88.0)
        >>> b.to_dict()["band_hz"], b.to_dict()["in_band"]
        ([70.0, 110.0], True)
        """
        return jsonable({**self.__dict__, "in_band": self.in_band})


def _chain_law(model):
    for law in model.laws:
        if law.spec.role == "contact" and "K" in law.values:
            return law
    raise ParameterError("booming needs a linear chain law with a stiffness K (linear_contact) in the model")


def chain_frequency(model) -> float:
    """Linear frequency (Hz) of the contact-branch centre: small oscillations with chains formed."""
    label = _chain_law(model).label
    centres = [e for e in model.equilibria().equilibria if e.kind == "centre" and label in e.branch.split("+")]
    if not centres:
        raise ParameterError(f"the model has no centre on the branch of {label}: chains make no equilibrium")
    return float(centres[0].frequency_hz)


def _fast_chain_frequency(model, name: str, law):
    """``chain_frequency`` as a function of the stiffness, compiled once
    (:class:`~granosc.analysis.parametric.ParametricModel`), for root finding on ``K``."""
    if model.contraction is not None:
        return lambda K: chain_frequency(model.with_parameter(name, K))
    from .parametric import ParametricModel

    pm = ParametricModel(model, [name])
    onset = float(law.domain.lower) if law.domain.lower is not None else 0.0

    def freq(K):
        centres = [e for e in pm.equilibria((K,)) if e.kind == "centre" and e.nu >= onset]
        if not centres:
            raise ParameterError(f"the model has no centre on the branch of {law.label}: chains make no equilibrium")
        return math.sqrt(centres[0].slope / pm.inertia((K,))) / (2 * math.pi)

    return freq


def booming(model_file, registry=None) -> Booming:
    """Run the booming computation for a model file with a ``[booming]`` table.

    The Hertz stiffness of the grains (``[booming]``: shear modulus ``G``,
    Poisson ratio ``psi``, contacts ``k``) at the model's steady pressure, the
    chain-regime frequency it gives, and the stiffnesses whose frequency is
    each end of the booming band.

    Parameters
    ----------
    model_file : granosc.io.modelfile.ModelFile
        A model with a chain law (``linear_contact``) and a ``[booming]`` table.
    registry : Registry, optional
        Where the stiffness and pressure relations are found (default: the
        process-wide one).

    Returns
    -------
    Booming

    Raises
    ------
    granosc.ParameterError
        No ``[booming]`` table, no chain law with a ``K``, no ``p0``, or no
        stiffness gives a frequency of the band.

    Examples
    --------
    >>> import granosc
    >>> result = booming(granosc.scenario_model("booming_quartz"))
    >>> round(result.chain_frequency_hz), result.band_hz, [round(k) for k in result.needed_stiffness]  # Hz, Hz, N/m
    (2216, (70.0, 110.0), [65, 161])
    """
    registry = default_registry(registry)
    settings = model_file.booming
    if settings is None:
        raise ParameterError("no [booming] table (G, psi, contacts, band)")
    model = model_file.model
    law = _chain_law(model)
    name = f"{law.label}.K"
    if "p0" in model.constants:
        p0 = float(model.constant("p0"))
    else:  # the laws do not need p0: ask the relation that provides it, its layer inputs from the model
        pressure = registry.provider("p0")
        if pressure is None:
            raise ParameterError("booming needs the steady pressure p0: give it in [flow] (no relation provides it)")
        p0 = float(
            pressure.evaluate(
                **{p.name: float(model.constant(p.name)) for p in pressure.parameters if p.name in LAYER_PARAMETERS}
            )
        )
    if settings.stiffness is None:
        stiffness = roles.relation_for(
            registry, roles.CONTACT_STIFFNESS, choose="name one in BoomingSettings.stiffness"
        )
    else:
        stiffness = roles.check_role(registry.relation(settings.stiffness), roles.CONTACT_STIFFNESS)
    # the material from [booming]; d, p0 and nu0 (and any other layer input) from the model
    inputs = {"G": settings.G, "psi": settings.psi, "k": settings.contacts, "p0": p0, "nu0": float(model.nu0)}
    for p in stiffness.parameters:
        if p.name not in inputs and p.name in LAYER_PARAMETERS:
            inputs[p.name] = float(model.constant(p.name))
    K = float(stiffness.evaluate(**{k: v for k, v in inputs.items() if k in stiffness.parameter_names}))
    mg_d = model_file.units.stiffness
    freq = _fast_chain_frequency(model, name, law)

    hertz_model = model.with_parameter(name, K)
    f_hertz = chain_frequency(hertz_model)
    f_orbit = None
    if model_file.initial is not None:
        start, rate = model_file.start(hertz_model)
        ob = orbit(hertz_model, start, rate)
        f_orbit = ob.frequency_hz if ob.kind == "periodic" else None

    def needed(target):
        # the frequency rises with K: walk by decades from the Hertz value to a
        # bracket (softer chains may make no centre at all), then bisect in log K
        x0 = math.log(K)
        step = math.log(10.0) * (-1 if f_hertz > target else 1)
        x1 = x0
        for _ in range(16):
            x1 = x0 + step
            try:
                if (freq(math.exp(x1)) - target) * (f_hertz - target) <= 0:
                    break
            except ParameterError:
                raise ParameterError(
                    f"no stiffness gives {target:g} Hz: below {math.exp(x0) / mg_d:.3g} mg/d "
                    "the chains make no equilibrium"
                ) from None
            x0 = x1
        else:
            raise ParameterError(f"no stiffness within 16 decades gives {target:g} Hz")
        a, b = sorted((x0, x1))
        return math.exp(optimize.brentq(lambda x: freq(math.exp(x)) - target, a, b, xtol=1e-13))

    low, high = (needed(f) for f in settings.band)
    target = math.sqrt(settings.band[0] * settings.band[1])
    K_target = needed(target)
    check = chain_frequency(model.with_parameter(name, K_target))  # fed back through the full analysis
    return Booming(
        chain_law=law.label,
        p0=p0,
        hertz_stiffness=K,
        hertz_stiffness_mg_d=K / mg_d,
        chain_frequency_hz=f_hertz,
        orbit_frequency_hz=f_orbit,
        band_hz=settings.band,
        needed_stiffness=(low, high),
        needed_stiffness_mg_d=(low / mg_d, high / mg_d),
        target_hz=target,
        target_stiffness_mg_d=K_target / mg_d,
        target_check_hz=check,
    )
