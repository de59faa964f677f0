"""Faces of the results for people: text reports, figures, and the paper's reproduction.

Owns the text the CLI prints (:mod:`.report`), matplotlib figures
(:mod:`.plot`) and ``granosc reproduce`` (:mod:`.reproduce`: experiments run
and written as figures, ``summary.json`` and ``summary.md``).  JSON, CSV and
LaTeX of a single result stay on the result itself (``to_dict``,
``write_csv``, ``_repr_latex_``).

May import: :mod:`granosc.analysis`, :mod:`granosc.io`, and everything below
them.  Never the CLI.
"""
