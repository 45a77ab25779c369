"""The three-valued answer of every petrikit decision procedure.

A verdict is TRUE, FALSE or UNKNOWN (the procedure's input was partial, or a limit stopped
it). It refuses ``bool()``: ``if verdict:`` would silently take UNKNOWN, or FALSE, as true,
so compare instead (``verdict is Verdict.TRUE``). In JSON a verdict is ``true``, ``false``
or ``null`` (:meth:`Verdict.to_json`).
"""

from __future__ import annotations

import enum


class Verdict(enum.Enum):
    """The answer of a decision procedure; UNKNOWN when its input was partial.

    Examples
    --------
    >>> Verdict.of(3 > 2), Verdict.from_optional(None).to_json()
    (<Verdict.TRUE: 'true'>, None)
    >>> bool(Verdict.FALSE)
    Traceback (most recent call last):
    ...
    TypeError: a Verdict has no truth value (UNKNOWN is neither); compare with Verdict.TRUE
    """

    TRUE = "true"
    FALSE = "false"
    UNKNOWN = "unknown"

    def __bool__(self) -> bool:
        raise TypeError(
            "a Verdict has no truth value (UNKNOWN is neither); compare with Verdict.TRUE"
        )

    @classmethod
    def of(cls, value: bool) -> Verdict:
        """TRUE or FALSE from a bool.

        Parameters
        ----------
        value : bool

        Returns
        -------
        Verdict
        """
        return cls.TRUE if value else cls.FALSE

    @classmethod
    def from_optional(cls, value: bool | None) -> Verdict:
        """TRUE, FALSE, or UNKNOWN for None.

        Parameters
        ----------
        value : bool or None

        Returns
        -------
        Verdict
        """
        return cls.UNKNOWN if value is None else cls.of(value)

    @property
    def is_known(self) -> bool:
        """Whether the verdict is TRUE or FALSE."""
        return self is not Verdict.UNKNOWN

    def negated(self) -> Verdict:
        """FALSE for TRUE, TRUE for FALSE, UNKNOWN for UNKNOWN.

        Returns
        -------
        Verdict
        """
        if self is Verdict.UNKNOWN:
            return self
        return Verdict.FALSE if self is Verdict.TRUE else Verdict.TRUE

    def to_json(self) -> bool | None:
        """The verdict in JSON: ``true``, ``false``, or ``null`` for unknown.

        Returns
        -------
        bool or None
        """
        return None if self is Verdict.UNKNOWN else self is Verdict.TRUE
