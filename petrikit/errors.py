"""The petrikit exception tree: one root, leaves subclassing builtins."""

from __future__ import annotations


class PetriKitError(Exception):
    """Root of every error petrikit raises on purpose."""


class NetDefinitionError(PetriKitError, ValueError):
    """A net is ill-formed: unknown node, duplicate id, bad weight or marking."""


class PNMLError(PetriKitError, ValueError):
    """A PNML file cannot be read as a P/T net.

    Parameters
    ----------
    message : str
        The problem, in words.
    path : str, optional
        The file.
    line : int, optional
        1-based line of the offending element, where the parser knows it.
    element_id : str, optional
        The ``id`` of the offending element.
    """

    def __init__(
        self,
        message: str,
        path: str | None = None,
        line: int | None = None,
        element_id: str | None = None,
    ) -> None:
        self.message = message
        self.path = path
        self.line = line
        self.element_id = element_id
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.path or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        if self.element_id is not None:
            where += f": element '{self.element_id}'"
        return f"{where}: {self.message}"


class QueryError(PetriKitError, ValueError):
    """A reachability query or MCC formula cannot be parsed or names an unknown node."""


class FiringError(PetriKitError, ValueError):
    """A transition was fired in a marking that does not enable it."""


class FormulaTooLargeError(PetriKitError, ValueError):
    """A formula's linear DNF would exceed its cap on the number of disjuncts.

    Parameters
    ----------
    max_disjuncts : int
        The cap that was exceeded.
    """

    def __init__(self, max_disjuncts: int) -> None:
        self.max_disjuncts = max_disjuncts
        super().__init__(f"the linear DNF of the formula exceeds {max_disjuncts} disjuncts")


class LimitError(PetriKitError, ValueError):
    """A limit (states, bytes, seconds, nodes) is out of its range."""


class GraphError(PetriKitError, ValueError):
    """A reachability graph lacks what an analysis needs (its edges, its completeness), or
    is too large to export."""


class TokenOverflowError(PetriKitError, OverflowError):
    """A marking or an arc weight does not fit the 64-bit integers of the explorer."""


class UnknownModelError(PetriKitError, KeyError):
    """No built-in model has the given name."""

    def __str__(self) -> str:
        # KeyError's str() is the repr of its key; this error's argument is a message.
        return str(self.args[0]) if self.args else ""
