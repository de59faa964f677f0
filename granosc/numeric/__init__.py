"""The numeric edge: where sympy becomes numpy, and the numerical rules every solver shares.

Owns the compile layer (:mod:`.compile`: the only place that calls
``sympy.lambdify``; compiled models cached per model object, so a compiled
function can never belong to another model), the bracketing root finder
(:mod:`.roots`), the quadrature rules (:mod:`.quadrature`), and the array
engine (:mod:`.batch`, compiled by :mod:`.batch_compile`; its reductions
along short rows in :mod:`.rows`).  Solvers and
analyses above receive compiled callables and never touch sympy on a hot
path.

May import: :mod:`granosc.model` (to compile it), :mod:`granosc.laws`, the
foundation modules, numpy, scipy, sympy.
"""
