"""Scenarios granosc ships: the paper's numerical experiments as model files.

* ``fig6`` (the default model of ``granosc run``): paper fig. 6, strongly
  bumpy base with force chains, ``K = 2e5 mg/d``, under the adopted reading
  (``docs/physics-notes.md``); its experiment varies ``K`` over 2e4, 2e5,
  2e6 mg/d.
* ``fig6_literal``, ``fig6_literal_near``: the same under the two literal
  readings of where chains form, eq. 11 taken as written.
* ``fig6_contracted``, ``fig6_literal_contracted``: the adopted and the first
  literal reading with a stated stiffness contraction of the axis.
* ``fig4``: paper fig. 4, weakly bumpy base, one global cubic and three
  steady states.
* ``booming_quartz`` (the default model of ``granosc booming``): the paper's
  conclusion, fig. 6 with bulk quartz grains and their Hertz contact
  stiffness against the booming band.

Each file states the assumptions the paper leaves open and how its numbers
were obtained; :mod:`granosc_plugins.scenarios.claims` checks the paper's
claims on the results (``granosc reproduce``).
"""

from __future__ import annotations

from granosc import Scenario, hookimpl

from . import claims

SCENARIOS = (
    Scenario.from_resource(
        __name__,
        "fig6.toml",
        default=True,
        claims=claims.fig6,
        summary="paper fig. 6: cubic 0.566/0.600/0.667 plus linear chains, K = 2e5 mg/d, adopted reading",
    ),
    Scenario.from_resource(
        __name__,
        "fig6_literal.toml",
        claims=claims.fig6,
        summary="paper fig. 6, literal reading: chains from nu_max + 0.05 (nu_b - nu_max), eq. 11 as written",
    ),
    Scenario.from_resource(
        __name__,
        "fig6_literal_near.toml",
        claims=claims.fig6,
        summary="paper fig. 6, literal reading: chains from nu_b - 0.05 (nu_b - nu_max), eq. 11 as written",
    ),
    Scenario.from_resource(
        __name__,
        "fig6_contracted.toml",
        claims=claims.fig6,
        summary="paper fig. 6, adopted reading, with the stated contraction s = (K/2e5 mg/d)^(-0.3)",
    ),
    Scenario.from_resource(
        __name__,
        "fig6_literal_contracted.toml",
        claims=claims.fig6,
        summary="paper fig. 6, literal reading, with the stated contraction s = (K/2e5 mg/d)^(-0.3)",
    ),
    Scenario.from_resource(
        __name__,
        "booming_quartz.toml",
        default_for=("booming",),
        summary="the paper's conclusion: fig. 6 chains with the Hertz stiffness of bulk quartz, and the booming band",
    ),
    Scenario.from_resource(
        __name__,
        "fig4.toml",
        claims=claims.fig4,
        summary="paper fig. 4: one global cubic (local maximum 0.598), steady states 0.580, 0.605, 0.620, no chains",
    ),
)


@hookimpl
def granosc_register_scenarios(register):
    for scenario in SCENARIOS:
        register(scenario)
