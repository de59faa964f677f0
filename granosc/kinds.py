"""The base of granosc's kinds and statuses: string enums that read as their value.

A kind (``EquilibriumKind.CENTRE``, ``Outside.UNDEFINED``) is a
:class:`enum.StrEnum`: it compares equal to its string (``kind == "centre"``),
goes into JSON as that string, and here also shows as it in reprs, so that a
result printed in a notebook reads ``kind='centre'``.
"""

from __future__ import annotations

import enum

__all__ = ["Kind"]


class Kind(enum.StrEnum):
    """A string enum whose repr is its value's.

    Examples
    --------
    >>> class Colour(Kind):
    ...     RED = "red"
    >>> Colour.RED, Colour.RED == "red", Colour("red") is Colour.RED
    ('red', True, True)
    """

    def __repr__(self) -> str:
        return repr(self.value)
