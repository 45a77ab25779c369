"""Blocks: the wooden stick put in an arm's way (SPEC §4), as data and parsed from the CLI.

``--block ARM:LINK:START:DURATION`` (ARM 1 or 2; LINK ``upper_arm``, ``forearm`` or
``wrist``; START seconds from the start of the run; DURATION seconds). The stick arrives at
the link at START, against the link's motion (or towards the arm's base axis when the link
is still), presses for DURATION, and withdraws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from eventplan.cli_support import InputError

__all__ = ["BLOCK_LINKS", "MAX_BLOCK_S", "Block", "parse_block"]

#: Link name -> (DH link of verification.sim's ``link_point``, fraction along its segment).
BLOCK_LINKS: dict[str, tuple[int, float]] = {
    "upper_arm": (2, 0.5),
    "forearm": (3, 0.5),
    "wrist": (5, 0.0),
}
#: The longest block a run accepts [s] (issue 9: up to 60 s of simulated time).
MAX_BLOCK_S = 600.0


@dataclass(frozen=True)
class Block:
    """One use of the stick.

    Attributes
    ----------
    arm : int
        1 or 2.
    link : str
        ``upper_arm``, ``forearm`` or ``wrist``.
    start_s : float, s
        When the stick reaches the link: simulated time from the start of the run, or,
        with ``during``, from the start of that event's first occurrence.
    duration_s : float, s
        How long it presses.
    during : str or None
        A transition, ``t1`` or ``t1@2`` (its second occurrence): the block is timed from
        when that event starts (the named scenarios use this, so that a block lands in the
        event it is meant for whatever the timing).
    """

    arm: int
    link: str
    start_s: float
    duration_s: float
    during: str | None = None

    def __post_init__(self) -> None:
        if self.arm not in (1, 2):
            raise InputError(f"block arm {self.arm} should be 1 or 2")
        if self.link not in BLOCK_LINKS:
            raise InputError(f"block link {self.link!r} should be one of "
                             + ", ".join(BLOCK_LINKS))
        for name, value in (("start", self.start_s), ("duration", self.duration_s)):
            if not math.isfinite(value) or value < 0:
                raise InputError(f"block {name} {value} s should be a finite number >= 0")
        if self.during is None and self.start_s < 0.5:
            raise InputError(f"block start {self.start_s} s should be >= 0.5 s (the stick needs "
                             "0.3 s to come in)")
        if self.duration_s > MAX_BLOCK_S:
            raise InputError(f"block duration {self.duration_s} s should be at most "
                             f"{MAX_BLOCK_S:g} s")

    def to_dict(self) -> dict[str, object]:
        """The block as JSON-ready data.

        Returns
        -------
        dict
            ``arm``, ``link``, ``start_s``, ``duration_s``, ``during``.
        """
        return {"arm": self.arm, "link": self.link, "start_s": self.start_s,
                "duration_s": self.duration_s, "during": self.during}


def parse_block(text: str) -> Block:
    """Read ``ARM:LINK:START:DURATION``.

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    Block
        The validated block.

    Raises
    ------
    InputError
        Not four fields, or a field out of its domain; the message quotes the value.

    Examples
    --------
    >>> parse_block("1:forearm:2.5:1")
    Block(arm=1, link='forearm', start_s=2.5, duration_s=1.0)
    """
    parts = text.split(":")
    if len(parts) != 4:
        raise InputError(f"--block {text!r} should be ARM:LINK:START:DURATION, e.g. "
                         "1:forearm:2.5:1")
    arm, link, start, duration = parts
    try:
        arm_number = int(arm)
        start_s, duration_s = float(start), float(duration)
    except ValueError:
        raise InputError(f"--block {text!r}: ARM should be 1 or 2 and START, DURATION numbers "
                         "of seconds") from None
    try:
        return Block(arm_number, link, start_s, duration_s)
    except InputError as err:
        raise InputError(f"--block {text!r}: {err}") from None
