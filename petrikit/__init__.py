"""petrikit: Place/Transition nets, their analyses, PNML and the MCC examinations."""

from petrikit.errors import (
    FiringError,
    NetDefinitionError,
    PetriKitError,
    PNMLError,
    QueryError,
)
from petrikit.net import NetBuilder, PetriNet

__all__ = [
    "FiringError",
    "NetBuilder",
    "NetDefinitionError",
    "PNMLError",
    "PetriKitError",
    "PetriNet",
    "QueryError",
]
