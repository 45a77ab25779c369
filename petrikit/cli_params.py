"""Click parameter types shared by the command lines (``petrikit`` and ``eventplan``)."""

from __future__ import annotations

import math
from typing import Any

import click

__all__ = ["FiniteFloatRange"]


class FiniteFloatRange(click.FloatRange):
    """``click.FloatRange`` that also refuses NaN.

    Every comparison with NaN is false, so ``click.FloatRange`` lets ``nan`` through its
    bounds; a NaN time limit then never fires and a NaN timeout reaches the libraries as an
    error far from the option that caused it.
    """

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> Any:
        """The number, or a usage error naming the option (exit code 2).

        Parameters
        ----------
        value : Any
            What the user gave.
        param : click.Parameter, optional
        ctx : click.Context, optional

        Returns
        -------
        float
        """
        number = super().convert(value, param, ctx)
        if isinstance(number, float) and math.isnan(number):
            self.fail(f"{value!r} is not a number in the range {self._describe_range()}",
                      param, ctx)
        return number
