"""Other models made from a :class:`granosc.Model`, and the model as data.

A model is immutable: :meth:`~Variations.with_laws`,
:meth:`~Variations.with_parameter` and :meth:`~Variations.with_layer` return
new ones (a contracted model is changed on its base and contracted again).
:meth:`~Variations.describe` is the JSON-ready summary the reports print;
:meth:`~Variations.to_spec` and :meth:`~Variations.from_spec` are the plain
data a model is sent to another process as (the work is in :mod:`.spec`).
A part of :class:`~granosc.Model`, never made alone.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, cast

from ..errors import ParameterError, clip
from ..laws import Law, LawSum, as_value
from ..plugin import default_registry
from . import spec
from .formulas import Formulas
from .layer import LAYER_PARAMETERS, Layer

if TYPE_CHECKING:
    from ..plugin import Registry
    from .model import Model

__all__ = ["Variations"]


class Variations(Formulas):
    """New models from this one, its summary and its spec (a part of
    :class:`granosc.Model`).

    Examples
    --------
    >>> import granosc
    >>> granosc.scenario_model("fig6").model.with_layer(nu0=0.61)
    Model(cubic + linear_contact, nu0=0.610000000000000)
    """

    def _remade(self, laws: Law | LawSum | Iterable[Law], layer: Layer) -> Model:
        """A model of this class on ``laws`` and ``layer``, with the same
        registry and name (the class is :class:`~granosc.Model`, whose part
        this is; named through ``type`` so that this module need not import it)."""
        return cast("type[Model]", type(self))(laws, layer, registry=self._registry, name=self.name)

    def with_laws(self, laws: Law | LawSum | Iterable[Law]) -> Model:
        """Other laws on the same layer.

        Parameters
        ----------
        laws : Law, LawSum or iterable of Law
            The new laws, as for :class:`Model`.

        Raises
        ------
        ParameterError
            On a contracted model (change its base instead), or bad laws.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> fig6.with_laws(fig6.laws[:1])
        Model(cubic, nu0=0.600000000000000)
        """
        if self.contraction is not None:
            raise ParameterError(
                "a contracted model's laws are derived; change its base model (model.contraction.base) instead"
            )
        return self._remade(laws, self.layer)

    def with_parameter(self, name: str, value: Any) -> Model:
        """The model with one quantity changed: a layer quantity (``"nu0"``) or
        a law parameter as ``"<law label>.<parameter>"``.  A contracted model is
        changed on its base and contracted again (the rule sees the new value).

        Parameters
        ----------
        name : str
            A quantity name, as for :meth:`quantity`.
        value : float, str or sympy expression
            The new value, SI (or a string with a unit).

        Raises
        ------
        UnknownNameError, ParameterError
            An unknown name, or a value out of range.

        Examples
        --------
        >>> import granosc
        >>> stiffer = granosc.scenario_model("fig6").model.with_parameter("linear_contact.K", 821.84)
        >>> stiffer.laws[1].values["K"]  # N/m
        821.840000000000
        """
        if not isinstance(name, str):
            raise ParameterError(
                f"with_parameter: name = {clip(repr(name))}: expected a quantity name (a string "
                f"such as 'nu0' or 'linear_contact.K')"
            )
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_parameter(name, value))
        q = self.quantity(name)
        if q.law is None:
            return self.with_layer(**{q.name: value})
        return self.with_laws([law.with_values(**{q.key: value}) if law.label == q.law else law for law in self.laws])

    def with_layer(self, **changes: Any) -> Model:
        """The same laws on a layer with some quantities changed.

        Parameters
        ----------
        **changes : float, str, sympy expression or None
            As :meth:`Layer.replace`: layer quantities (SI) or relation
            parameters by name.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.with_layer(nu0=0.61).nu0
        0.610000000000000
        """
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_layer(**changes))
        return self._remade(self.laws, self.layer.replace(**changes))

    def describe(self) -> dict[str, Any]:
        """JSON-ready summary of the laws and constants (each with its SI
        unit and where it came from: given, or the relation that computed it).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.describe()["layer"]["T0"]
        {'value': 1.923080769397083e-05, 'unit': 'm^2/s^2', 'source': 'jenkins_berzi_temperature'}
        """
        consts = {}
        for k, v in self.constants.items():
            f = as_value(v)
            consts[k] = {
                "value": f if f is not None else str(v),
                "unit": LAYER_PARAMETERS[k].unit,
                "source": self.provenance.get(k, "given"),
            }
        laws = []
        for law, t in zip(self.laws, self.terms, strict=True):  # the analyses that describe a model have its terms
            d = law.to_dict()
            if t.singular:  # only where granosc derived edges: other laws as before
                d["domain_from_singularities"] = {
                    **t.domain.to_dict(),
                    "singularities": [{"side": side, "nu": x.nu, "kind": x.kind} for side, x in t.singular],
                }
            laws.append(d)
        return {"name": self.name, "laws": laws, "layer": consts}

    def to_spec(self) -> dict[str, Any]:
        """The model as plain data (law names and numbers), to rebuild it
        elsewhere with :meth:`from_spec`: in another process, say, where
        compiled functions cannot be sent.

        Examples
        --------
        >>> import granosc
        >>> list(granosc.scenario_model("fig6").model.to_spec())
        ['name', 'laws', 'layer', 'relation_parameters']
        """
        return spec.to_spec(cast("Model", self))  # a Variations is always the Model it is a part of

    @classmethod
    def from_spec(cls, data: dict[str, Any], registry: Registry | None = None) -> Model:
        """The model described by :meth:`to_spec` data.

        Parameters
        ----------
        data : dict
            What :meth:`to_spec` gave (plain data, JSON-safe).
        registry : Registry, optional
            Where the laws are looked up (default: the process-wide one).

        Examples
        --------
        >>> import granosc
        >>> spec = granosc.scenario_model("fig6").model.to_spec()
        >>> granosc.Model.from_spec(spec)
        Model(cubic + linear_contact, nu0=0.600000000000000)
        """
        laws, layer, name = spec.parts_from_spec(data, default_registry(registry))
        return cast("type[Model]", cls)(laws, layer, registry=registry, name=name)
