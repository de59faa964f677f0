"""Model files: TOML text in, a :class:`~granosc.Model` and its run settings out.

Owns the reader of model files (:mod:`.modelfile`: ``load``, ``loads``,
``load_scenario``, :class:`ModelFile` and the settings of ``[initial]``,
``[solve]``, ``[experiment]``, ``[contraction]``, ``[booming]``).  A file
can name laws and give numbers, and that is all: nothing in it is evaluated
as code, and every error names the file, the table, the key, the value and
what was expected.

May import: :mod:`granosc.model`, :mod:`granosc.plugin`, :mod:`granosc.laws`,
the foundation modules (units for quantities with units).
"""
