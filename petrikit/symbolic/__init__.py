"""Symbolic reachable sets of bounded P/T nets over binary decision diagrams (CUDD).

Beside the explicit explorer (:mod:`petrikit.analysis.reachability`), this package
computes the set of reachable markings as one BDD and reads every MCC answer off it:

* :mod:`~petrikit.symbolic.encoding`: each place gets the bits its structural bound needs;
* :mod:`~petrikit.symbolic.order`: a variable order from the net's structure;
* :mod:`~petrikit.symbolic.relation`: one relation per transition, over the places it
  touches only;
* :mod:`~petrikit.symbolic.image`: the chaining fixpoint, within explicit limits;
* :mod:`~petrikit.symbolic.answers`: counts, maxima, verdicts, formulas and witnesses.

See docs/symbolic.md.
"""

from __future__ import annotations

ENGINES = ("explicit", "symbolic", "auto")
"""The values of ``--engine`` (here, so that the command line needs no CUDD to list them)."""
