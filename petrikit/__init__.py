"""petrikit: Place/Transition nets, their analyses, PNML and the MCC examinations."""

from petrikit.errors import (
    FiringError,
    FormulaTooLargeError,
    GraphError,
    LimitError,
    NetDefinitionError,
    PetriKitError,
    PNMLError,
    QueryError,
    TokenOverflowError,
    UnknownModelError,
)
from petrikit.net import NetBuilder, PetriNet
from petrikit.verdict import Verdict

__all__ = [
    "FiringError",
    "FormulaTooLargeError",
    "GraphError",
    "LimitError",
    "NetBuilder",
    "NetDefinitionError",
    "PNMLError",
    "PetriKitError",
    "PetriNet",
    "QueryError",
    "TokenOverflowError",
    "UnknownModelError",
    "Verdict",
]
