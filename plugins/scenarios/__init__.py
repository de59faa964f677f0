"""Scenarios granosc ships: the paper's numerical experiments as model files.

``fig6`` (the default model of ``granosc run``): paper fig. 6, strongly bumpy
base with force chains, ``K = 2e5 mg/d``, under the adopted reading of
``docs/physics-notes.md`` (adopted readings).  Each file states the assumptions the paper
leaves open and how its numbers were obtained.
"""

from __future__ import annotations

from granosc import Scenario, hookimpl

SCENARIOS = (
    Scenario.from_resource(
        __name__, "fig6.toml", default=True,
        summary="paper fig. 6: cubic 0.566/0.600/0.667 plus linear chains, K = 2e5 mg/d, adopted reading",
    ),
)


@hookimpl
def granosc_register_scenarios(register):
    for scenario in SCENARIOS:
        register(scenario)
