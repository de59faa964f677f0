"""Model files: TOML text in, a :class:`~granosc.Model` and its run settings out.

Owns the reader of model files.  A file can name laws and give numbers, and
that is all: nothing in it is evaluated as code, and every error names the
file, the table, the key, the value and what was expected.

* :mod:`.modelfile`: ``load``, ``loads``, ``load_scenario`` and
  :class:`ModelFile` (import the settings classes from here too);
* :mod:`.extends`: ``[model] extends = "<scenario>"``, merged into one document;
* :mod:`.readers`: one small reader per table (``[grains]``, ``[flow]``,
  ``[[laws]]``, ``[contraction]``, ``[initial]``, ``[solve]``,
  ``[experiment]``, ``[booming]``);
* :mod:`.table`: :class:`Table`, one table with its source and place, which
  words every message;
* :mod:`.settings`: the frozen dataclasses of ``[initial]``, ``[solve]``,
  ``[experiment]``, ``[booming]``;
* :mod:`.roles`: relations asked for by what they compute (the mass of one
  grain, a contact stiffness), never by a plugin's name for them.

May import: :mod:`granosc.numeric` (the integrator names of ``[solve]``),
:mod:`granosc.model`, :mod:`granosc.plugin`, :mod:`granosc.laws`, the
foundation modules (units for quantities with units).
"""
