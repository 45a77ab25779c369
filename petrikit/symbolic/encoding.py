"""Binary encoding of markings: per place, the bits its structural bound needs.

A place's bound comes from the P-semiflows (y . M = y . M0 bounds every covered place
exactly, in integers) and, for places no semiflow covers, from the state-equation LP. A
place neither bounds is refused: the symbolic engine needs a finite encoding, and growing
it on the fly would make every relation depend on the reached set (docs/symbolic.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from petrikit.analysis.invariants import (
    SemiflowSet,
    SemiflowStatus,
    p_semiflows,
    structural_place_bounds,
)
from petrikit.analysis.structural import LPBoundsStatus, lp_place_bounds
from petrikit.errors import PetriKitError
from petrikit.net import PetriNet


class SymbolicError(PetriKitError, ValueError):
    """A net the symbolic engine cannot encode (a place without a structural bound)."""


@dataclass(frozen=True)
class PlaceEncoding:
    """The bits of one place.

    Attributes
    ----------
    place : int
        Row of the place in the net.
    bound : int
        Structural upper bound of the place [tokens].
    bits : int
        Number of binary digits, ``max(1, bound.bit_length())``.
    """

    place: int
    bound: int
    bits: int

    def current(self, bit: int) -> str:
        """Name of the current-state variable of binary digit ``bit`` (0 = least).

        Parameters
        ----------
        bit : int
            The digit, 0 the least significant.

        Returns
        -------
        str
        """
        return f"x{self.place}_{bit}"

    def next(self, bit: int) -> str:
        """Name of the next-state variable of binary digit ``bit``.

        Parameters
        ----------
        bit : int
            The digit, 0 the least significant.

        Returns
        -------
        str
        """
        return f"y{self.place}_{bit}"


@dataclass(frozen=True)
class MarkingEncoding:
    """One :class:`PlaceEncoding` per place, in net order, and how the bounds were found.

    Attributes
    ----------
    places : tuple of PlaceEncoding
    techniques : tuple of str
        ``"p-semiflows"`` and/or ``"lp"``: what bounded the places.
    """

    places: tuple[PlaceEncoding, ...]
    techniques: tuple[str, ...]

    @property
    def n_bits(self) -> int:
        """Total number of current-state variables."""
        return sum(p.bits for p in self.places)


def place_bounds(net: PetriNet, max_seconds: float | None = None,
                 semiflows: SemiflowSet | None = None,
                 ) -> tuple[list[int | None], tuple[str, ...], bool]:
    """Structural upper bound of every place: P-semiflows first, the LP for the rest.

    Parameters
    ----------
    net : PetriNet
    max_seconds : float, optional
        Wall-clock budget of both steps together [s].
    semiflows : SemiflowSet, optional
        The net's P-semiflows, if already computed.

    Returns
    -------
    bounds : list of int or None
        Per place, in net order [tokens]; None where neither step bounds the place.
    techniques : tuple of str
        The steps that bounded some place.
    timed_out : bool
        Whether a step stopped at its time limit (a missing bound may then exist).
    """
    started = time.perf_counter()
    if semiflows is None:
        semiflows = p_semiflows(net,
                                max_seconds=None if max_seconds is None else max_seconds / 2)
    by_id = structural_place_bounds(net, semiflows)
    bounds: list[int | None] = [by_id[p] for p in net.place_ids]
    techniques = ["p-semiflows"] if any(b is not None for b in bounds) else []
    timed_out = semiflows.status is SemiflowStatus.PARTIAL_MAX_SECONDS
    missing = [net.place_ids[i] for i, b in enumerate(bounds) if b is None]
    if missing:
        left = None if max_seconds is None else max(
            0.1, max_seconds - (time.perf_counter() - started))
        lp = lp_place_bounds(net, missing, max_seconds=left)
        timed_out |= lp.status is LPBoundsStatus.PARTIAL_MAX_SECONDS
        if lp.status is not LPBoundsStatus.OUT_OF_RANGE:
            for pid, bound in lp.bounds.items():
                if bound is not None:
                    bounds[net.place_index(pid)] = bound
                    if "lp" not in techniques:
                        techniques.append("lp")
    return bounds, tuple(techniques), timed_out


def encode(net: PetriNet, max_seconds: float | None = None,
           semiflows: SemiflowSet | None = None) -> MarkingEncoding:
    """The encoding of ``net``'s markings.

    Parameters
    ----------
    net : PetriNet
    max_seconds : float, optional
        Budget of the bound computation [s].
    semiflows : SemiflowSet, optional
        The net's P-semiflows, if already computed.

    Returns
    -------
    MarkingEncoding

    Raises
    ------
    SymbolicError
        If a place has no structural bound (the net may be unbounded).

    Examples
    --------
    >>> from petrikit.models import carry_feedback
    >>> enc = encode(carry_feedback())
    >>> {p.bits for p in enc.places}, enc.techniques
    ({1}, ('p-semiflows',))
    """
    bounds, techniques, timed_out = place_bounds(net, max_seconds, semiflows)
    unbounded = [net.place_ids[i] for i, b in enumerate(bounds) if b is None]
    if unbounded:
        shown = ", ".join(f"'{p}'" for p in unbounded[:5])
        more = f" and {len(unbounded) - 5} more" if len(unbounded) > 5 else ""
        if timed_out:
            raise SymbolicError(
                f"net '{net.name}': the structural bound of place {shown}{more} was not "
                "found within the time limit; the symbolic engine needs a bound for every "
                "place")
        raise SymbolicError(
            f"net '{net.name}': place {shown}{more} has no structural bound (no P-semiflow "
            "covers it and the state-equation LP is unbounded or ran out of time); the "
            "symbolic engine encodes bounded places only: use the explicit engine")
    places = tuple(PlaceEncoding(i, int(b), max(1, int(b).bit_length()))
                   for i, b in enumerate(bounds) if b is not None)
    return MarkingEncoding(places, techniques)
