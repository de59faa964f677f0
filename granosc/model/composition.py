"""Putting laws together: one label per law, one symbol per parameter.

A model names its laws by label (``chains.K``) and does its algebra with the
sympy symbols of the parameters left symbolic.  Two laws built independently
can clash on both:

- *labels*: two laws with the default label (their registry name) are
  numbered (``cubic``, ``cubic_2``); two laws *given* the same label are
  refused, since a name such as ``chains.K`` would be ambiguous;
- *symbols*: a parameter left symbolic is the symbol of its name (``K``), so
  a ``K`` in Pa of one law and the ``K`` in N/m of ``linear_contact`` would
  be one sympy symbol, which is wrong algebra.  Here each law that leaves a
  clashing parameter symbolic gets its own symbol, ``<name>_<label>``
  (``K_chains``, printed :math:`K_{chains}`), unless every law that has it
  declares it :attr:`~granosc.Parameter.shared` (the chain onset
  ``nu_star``), in which case they keep the one symbol and must agree in
  unit.  A symbol the user wrote into a value (``K=sp.Symbol("k")``) is the
  user's own algebra and is never renamed.
"""

from __future__ import annotations

from collections import defaultdict

import sympy as sp

from ..errors import ParameterError
from ..laws import Law, Parameter

__all__ = ["compose_laws"]


def compose_laws(laws: tuple[Law, ...]) -> tuple[Law, ...]:
    """``laws`` with unique labels and distinct parameter symbols (see the module).

    Parameters
    ----------
    laws : tuple of Law
        The laws of a model, in order.

    Returns
    -------
    tuple of Law
        The same laws, relabelled (``cubic_2``) or with renamed symbols
        (``K_chains``) where they clash.

    Raises
    ------
    ParameterError
        For two laws given the same label, or a shared parameter whose
        laws give it different units.

    Examples
    --------
    >>> import granosc
    >>> chain = granosc.law("linear_contact", K=400.0, nu_star=0.6)
    >>> [law.label for law in compose_laws((chain, chain))]
    ['linear_contact', 'linear_contact_2']
    >>> chains = granosc.law("linear_contact", symbolic=True, label="chains")
    >>> wall = granosc.law("linear_contact", symbolic=True, label="wall")
    >>> [law.values["K"] for law in compose_laws((chains, wall))]
    [K_chains, K_wall]
    """
    return _distinct_symbols(_unique_labels(laws))


def _unique_labels(laws: tuple[Law, ...]) -> tuple[Law, ...]:
    given: dict[str, Law] = {}
    for law in laws:
        if law.label_given:
            if law.label in given:
                raise ParameterError(
                    f"two laws are labelled {law.label!r} ({given[law.label].name} and {law.name}); "
                    "a label names one law (in <label>.<parameter>): give each its own"
                )
            given[law.label] = law
    taken = set(given)
    count: dict[str, int] = {}
    out = []
    for law in laws:
        if law.label_given:
            out.append(law)
            continue
        # the first keeps the law's name, the next are numbered from 2
        # (cubic, cubic_2), skipping labels given to other laws
        n = count.get(law.label, 0)
        label = law.label if n == 0 else f"{law.label}_{n + 1}"
        while label in taken:
            n += 1
            label = f"{law.label}_{n + 1}"
        count[law.label] = n + 1
        taken.add(label)
        out.append(law if label == law.label else law.with_label(label))
    return tuple(out)


def _left_symbolic(law: Law) -> list[Parameter]:
    """The parameters of ``law`` whose value is still their own symbol."""
    return [p for p in law.construction.parameters if law.values.get(p.name) == p.symbol]


def _distinct_symbols(laws: tuple[Law, ...]) -> tuple[Law, ...]:
    owners: dict[sp.Symbol, list[tuple[int, Parameter]]] = defaultdict(list)
    for i, law in enumerate(laws):
        for p in _left_symbolic(law):
            owners[p.symbol].append((i, p))
    renames: dict[int, dict[str, sp.Symbol]] = defaultdict(dict)
    for sym, own in owners.items():
        if len(own) < 2:
            continue
        shared = [(i, p) for i, p in own if p.shared]
        units = {p.unit for _, p in shared}
        if len(units) > 1:
            which = ", ".join(f"{laws[i].label} ({laws[i].name}): {p.unit}" for i, p in shared)
            raise ParameterError(
                f"parameter {sym} is declared shared by several laws with different units ({which}); "
                "a shared parameter is one quantity and needs one unit"
            )
        if len(shared) == len(own):
            continue
        for i, p in own:  # the shared ones keep the one symbol
            if not p.shared:
                renames[i][p.name] = p.symbol_named(f"{p.name}_{laws[i].label}")
    return tuple(law.with_values(**renames[i]) if i in renames else law for i, law in enumerate(laws))
