"""The named scenarios of the paper's experiment (SPEC §4, issue 9 §4).

Each is a set of blocks timed from the event they are meant for (``Block.during``), so
that the stick lands in that event whatever the task's timing:

- ``nominal``: no block;
- ``block-free``: the stick against arm 1's forearm for 1 s during its second fetch (t1,
  an unsynchronised event, while arm 2 delivers the first workpiece); ``block-free-long``
  the same for 60 s; ``block-free-upper-arm`` and ``block-free-wrist`` on those links;
- ``block-sync``: the stick against arm 2's forearm for 1 s during the first move to the
  handover (t3, synchronised): both arms stop, both resume.
"""

from __future__ import annotations

from dataclasses import dataclass

from eventplan.experiment.blocks import Block

__all__ = ["SCENARIOS", "Scenario"]


@dataclass(frozen=True)
class Scenario:
    """A named experiment.

    Attributes
    ----------
    name : str
        Its name on the command line.
    summary : str
        One line for ``eventplan run --list``.
    blocks : tuple of Block
        The sticks it puts in the arms' way.
    """

    name: str
    summary: str
    blocks: tuple[Block, ...] = ()


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("nominal", "every workpiece carried, no obstacle"),
    Scenario("block-free", "stick on arm 1's forearm for 1 s during its 2nd fetch (t1)",
             (Block(1, "forearm", 1.0, 1.0, during="t1@2"),)),
    Scenario("block-free-long", "stick on arm 1's forearm for 60 s during its 2nd fetch (t1)",
             (Block(1, "forearm", 1.0, 60.0, during="t1@2"),)),
    Scenario("block-free-upper-arm", "stick on arm 1's upper arm for 1 s during t1 (2nd)",
             (Block(1, "upper_arm", 1.0, 1.0, during="t1@2"),)),
    Scenario("block-free-wrist", "stick on arm 1's wrist for 1 s during t1 (2nd)",
             (Block(1, "wrist", 1.0, 1.0, during="t1@2"),)),
    Scenario("block-sync", "stick on arm 2's forearm for 1 s during the handover move (t3)",
             (Block(2, "forearm", 2.0, 1.0, during="t3"),)),
)}
