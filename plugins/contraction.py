"""Rules for the stiffness contraction of the volume-fraction axis.

The paper contracts the volume-fraction axis as the particle stiffness rises
but gives no formula (docs/physics-notes.md).  A rule here is a relation for
the scale factor ``s`` that a model file names in its ``[contraction]``
table; it is a stated choice, not a fit:

``contraction_power_rule``
    ``s = (K/K_ref)^(-beta)``: no contraction at ``K_ref``, stiffer contacts
    contract (``beta > 0``), softer ones expand.
"""

from __future__ import annotations

from granosc import Parameter, Relation, hookimpl

RULES = (
    Relation(
        name="contraction_power_rule",
        quantity="s",
        unit="1",
        summary="scale factor of the volume-fraction axis, s = (K/K_ref)^(-beta)",
        parameters=(
            Parameter("K", "N/m", "contact stiffness the contraction follows", lower=0.0),
            Parameter("K_ref", "N/m", "stiffness with no contraction (s = 1)", lower=0.0),
            Parameter(
                "beta", "1", "exponent: how fast stiffer contacts contract the axis", lower=0.0, lower_open=False
            ),
        ),
        formula=lambda K, K_ref, beta: (K / K_ref) ** (-beta),
        reference="a stated choice for the paper's unspecified contraction (its section 3.2)",
    ),
)


@hookimpl
def granosc_register_relations(register):
    for rule in RULES:
        register(rule)
