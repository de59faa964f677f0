"""Plain-text reports of laws and models, for the CLI and for print()."""

from __future__ import annotations

import math

import sympy as sp

from ..analysis.results import EquilibriumAnalysis
from ..io import roles
from ..laws import LawSpec, Relation, as_value
from ..model.contraction import ContractionRule
from ..model.layer import LAYER_PARAMETERS
from ..model.model import Model
from ..units import ReducedUnits

__all__ = ["reduced_units", "model_text", "law_text", "relation_text", "analysis_text"]


def reduced_units(model: Model) -> ReducedUnits | None:
    """The reduced units of the model's grains, if ``d``, ``g`` and ``rho_s`` are numbers.

    Parameters
    ----------
    model : granosc.Model
        Its ``d`` (m), ``g`` (m/s^2) and ``rho_s`` (kg/m^3) give the units.

    Returns
    -------
    granosc.units.ReducedUnits or None
        ``None`` when one of them is missing or symbolic.

    Examples
    --------
    >>> import granosc
    >>> reduced_units(granosc.scenario_model("fig6").model)
    ReducedUnits(d=0.0004, g=9.81, m=8.377580409572784e-08)
    >>> reduced_units(granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic())) is None
    True
    """
    d, g, rho = model.number("d"), model.number("g"), model.number("rho_s")
    if not (d and g and rho):
        return None
    # m from the relation that gives the mass of one grain (io.roles.GRAIN_MASS), as a model file does
    return roles.reduced_units(model.registry, d=d, g=g, rho_s=rho)


def _value(v, unit: str, units: ReducedUnits | None) -> str:
    f = as_value(v)
    if f is None:
        return str(v)
    text = f"{f:.6g}" + ("" if unit == "1" else f" {unit}")
    if units is not None:
        if unit == "N/m":
            text += f"  ({f / units.stiffness:.4g} mg/d)"
        elif unit == "m" and f > 0:
            text += f"  ({f / units.d:.4g} d)"
        elif unit == "m^2/s^2":
            text += f"  ({f / (units.g * units.d):.5g} g d)"
    if unit == "rad":
        text += f"  ({math.degrees(f):.4g} deg)"
    return text


def model_text(model: Model, title: str = "", description: str = "") -> str:
    """The laws, their parameters and the layer constants of ``model``.

    Values in SI with their units, and in reduced units where the grains
    give them (``mg/d``, ``d``, ``g d``); where each computed constant came from.

    Parameters
    ----------
    model : granosc.Model
        The model to describe.
    title : str
        A heading (``model: <title>``), if given.
    description : str
        A line under the heading, if given.

    Examples
    --------
    >>> import granosc
    >>> print(model_text(granosc.scenario_model("fig6").model, "fig6"))  # doctest: +ELLIPSIS
    model: fig6
    <BLANKLINE>
    laws:
      cubic: cubic [calibrated] - van-der-Waals-like cubic ...
      linear_contact: linear_contact - force chains ...
        K        = 410.92 N/m  (2e+05 mg/d)
        nu_star  = 0.600934
        active  : nu >= 0.600934 (zero outside)
    <BLANKLINE>
    layer:
    ...
      T0     = 1.92308e-05 m^2/s^2  (0.0049008 g d)   (from jenkins_berzi_temperature)
      p0     = 112.272 Pa   (from hydrostatic_pressure)
    """
    units = reduced_units(model)
    lines = []
    if title:
        lines += [f"model: {title}"]
    if description:
        lines += [f"  {description}"]
    lines += ["", "laws:"]
    terms = {t.law.label: t for t in model.terms}
    for law in model.laws:
        c = law.construction
        how = "" if c.name == "default" else f" [{c.name}]"
        lines.append(f"  {law.label}: {law.name}{how} - {law.spec.summary}")
        for p in c.parameters:
            lines.append(f"    {p.name:<8} = {_value(law.values[p.name], p.unit, units)}")
        for k, v in law.derived.items():
            v = model.substitute(v)
            unit = c.derived_units.get(k, "1")
            lines.append(f"    {k:<8} = {_value(v, unit, units)}   (derived)")
        term = terms[law.label]
        if term.singular:  # edges granosc derived from singularities (the law declares no domain)
            found = "; ".join(
                f"{side} edge at a {x.kind} of its pressure (nu = {x.nu:.6g})" for side, x in term.singular
            )
            lines.append(f"    active  : {term.domain.text()}; no domain declared, {found}")
        else:
            lines.append(f"    active  : {law.domain.text()}")
        if not law.subtract_steady:
            lines.append("    as written: not measured from its value at nu0 (nu0 need not be an equilibrium)")
    contraction = model.contraction
    if contraction is not None:
        rule = contraction.rule
        # a rule from a model file is a ContractionRule; one given in Python may be any function
        how = (
            rule.text()
            if isinstance(rule, ContractionRule)
            else "a fixed scale"
            if rule is None
            else f"the function {getattr(rule, '__qualname__', repr(rule))}"
        )
        lines += [
            "",
            f"contraction: nu -> {contraction.origin:.6g} + {contraction.scale:.6g} "
            f"(nu - {contraction.origin:.6g}) on the {' and '.join(contraction.roles)} laws, "
            f"scale from {how}",
        ]
        if contraction.description:
            lines.append(f"  {contraction.description}")
    lines += ["", "layer:"]
    for name, value in model.constants.items():
        p = LAYER_PARAMETERS[name]
        src = model.provenance.get(name, "given")
        src = "" if src == "given" else f"   (from {src})"
        lines.append(f"  {name:<6} = {_value(value, p.unit, units)}{src}")
    return "\n".join(lines)


def analysis_text(analysis: EquilibriumAnalysis) -> str:
    """The equilibria table and the domain edges (``p1`` there in Pa, and any jump).

    Parameters
    ----------
    analysis : granosc.EquilibriumAnalysis
        What :meth:`granosc.Model.equilibria` gave.

    Examples
    --------
    >>> import granosc
    >>> print(analysis_text(granosc.scenario_model("fig6").model.equilibria()))  # doctest: +ELLIPSIS
    <BLANKLINE>
    equilibria:
      nu        nu1 ...
    ...
    domain edges:
      nu = 0.600934: lower edge of linear_contact  (p1 = -1.205 Pa, continuous)
    """
    lines = ["", "equilibria:", _indent(analysis.table())]
    if analysis.edges:
        lines += ["", "domain edges:"]
        for e in analysis.edges:
            jump = "continuous" if e.continuous else f"jump {e.p1_below:.4g} -> {e.p1_above:.4g} Pa"
            lines.append(f"  nu = {e.nu:.6f}: {e.side} edge of {e.law}  (p1 = {e.p1_above:.4g} Pa, {jump})")
    return "\n".join(lines)


def _indent(text: str) -> str:
    return "\n".join("  " + line for line in text.splitlines())


def _heading(kind: str, item, origin: str) -> list[str]:
    lines = [f"{kind} {item.name}: {item.summary}"]
    if origin:
        lines.append(f"  provided by {origin}")
    if item.reference:
        lines.append(f"  reference: {item.reference}")
    return lines


def _parameter_line(p) -> str:
    unit = "" if p.unit == "1" else f" [{p.unit}]"
    default = "required" if p.default is None else f"default {p.default:g}"
    return f"{p.name}{unit}: {p.description}; {p.range_text()}; {default}"


def law_text(spec: LawSpec, origin: str = "") -> str:
    """Formula (pretty and LaTeX), parameters and domain of a law.

    What ``granosc show LAW`` prints: each construction's pressure (Pa),
    its parameters with units, ranges and defaults, and where it acts.

    Parameters
    ----------
    spec : granosc.LawSpec
        The registered law.
    origin : str
        The plugin that provides it, if known.

    Examples
    --------
    >>> import granosc
    >>> print(law_text(granosc.get_registry().law_spec("linear_contact"), "contact"))  # doctest: +ELLIPSIS
    law linear_contact: force chains spanning the flow, linear in nu - nu_star with stiffness K
      provided by contact
    ...
        LaTeX: \\frac{3 \\sqrt{2} K \\nu_{0} \\left(\\nu - \\nu_{star}\\right)}{\\pi d}
        parameters:
          K [N/m]: contact stiffness of a grain pair (paper eq. 8); 0 < K; required
          nu_star: volume fraction at which chains reach the base; 0 < nu_star < 1; required
        active where: nu >= nu_star (zero outside)
    """
    lines = _heading("law", spec, origin)
    lines.append(f"  role: {spec.role}")
    for c in spec.constructions:
        symbols = c.symbols()
        expr = sp.sympify(c.pressure(**symbols))
        dom = c.domain(**symbols) if c.domain is not None else None
        head = "" if c.name == "default" else f"construction {c.name!r}: {c.description}"
        lines.append("")
        if head:
            lines.append("  " + head)
        lines.append("    p =")
        lines += ["      " + line for line in sp.pretty(expr, use_unicode=False, wrap_line=False).splitlines()]
        lines.append(f"    LaTeX: {sp.latex(expr)}")
        lines.append("    parameters:")
        lines += [f"      {_parameter_line(p)}" for p in c.parameters]
        if c.ordered:
            lines.append(f"      constraint: {' < '.join(c.ordered)}")
        if c.derived is not None:
            for k, v in c.derived(**symbols).items():
                lines.append(f"    derived {k} = {v}")
        lines.append(f"    active where: {dom.text() if dom is not None else 'everywhere (0 < nu < 1)'}")
    return "\n".join(lines)


def relation_text(rel: Relation, origin: str = "") -> str:
    """Formula and inputs of a relation.

    Parameters
    ----------
    rel : granosc.Relation
        The registered relation.
    origin : str
        The plugin that provides it, if known.

    Examples
    --------
    >>> import granosc
    >>> print(relation_text(granosc.relation("particle_mass")))  # doctest: +ELLIPSIS
    relation particle_mass: mass of one spherical grain, rho_s pi d^3/6 ...
      m [kg] =
    ...
      LaTeX: m = \\frac{\\pi d^{3} \\rho_{s}}{6}
      inputs:
        rho_s [kg/m^3]: grain material density; 0 < rho_s; required
        d [m]: grain diameter; 0 < d; required
    """
    lines = _heading("relation", rel, origin)
    unit = "" if rel.unit == "1" else f" [{rel.unit}]"
    lines.append(f"  {rel.quantity}{unit} =")
    lines += ["    " + line for line in sp.pretty(rel.expression(), use_unicode=False, wrap_line=False).splitlines()]
    lines.append(f"  LaTeX: {rel.latex()}")
    if rel.provides:
        lines.append(f"  the default way to compute the layer quantity {rel.quantity}")
    lines.append("  inputs:")
    lines += [f"    {_parameter_line(p)}" for p in rel.parameters]
    return "\n".join(lines)


def trajectory_text(tr) -> str:
    """Integrated against exact orbit figures."""
    ex = tr.exact
    reduced = f" ({tr.frequency_reduced:.4g} sqrt(g/d))" if tr.frequency_reduced is not None else ""
    lines = [
        "",
        f"orbit ({tr.method}, rtol {tr.rtol:g}, {tr.steps} steps, {tr.duration:.6g} s):",
        f"  period      integrated {tr.period:.10g} s   exact {ex.period:.10g} s   "
        f"relative difference {tr.period_relative_difference:+.2e}",
        f"  frequency   {tr.frequency_hz:.6g} Hz{reduced}",
        f"  amplitude   {tr.amplitude:.6g}   (exact {ex.amplitude:.6g})"
        if ex.amplitude is not None
        else f"  amplitude   {tr.amplitude:.6g}",
        f"  nu range    {tr.nu_min:.8f} to {tr.nu_max:.8f}",
        f"  orbit kind  {ex.kind}" + ("  (near a separatrix)" if ex.near_separatrix else ""),
    ]
    if tr.crossings:
        lines.append("  crossings   " + ", ".join(f"{k}: {v}" for k, v in tr.crossings.items()))
    lines.append(f"  energy drift {tr.energy_drift:.2e} (max |E - E0| / max kinetic energy)")
    return "\n".join(lines)
