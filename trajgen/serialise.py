"""JSON encoding of floats, one way for every package (docs/conventions.md, "Results").

JSON has no infinity and no NaN: an infinite value is the string ``"inf"`` (``"-inf"``),
and ``None`` (JSON ``null``) means unknown or not defined. NaN is never written: a NaN
is "not defined" and becomes ``None``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["json_number", "json_numbers", "json_value"]


def json_number(x: float | int | None) -> float | int | str | None:
    """``x`` as JSON-ready data: a finite number as itself, ±inf as ``"inf"``/``"-inf"``.

    Parameters
    ----------
    x : float, int or None
        The value; ``None`` and NaN (unknown or not defined) become ``None``.

    Returns
    -------
    float, int, str or None
        An ``int`` stays an ``int`` (``bool`` is refused: it is not a number here).

    Raises
    ------
    TypeError
        ``x`` is a bool or not a real number.

    Examples
    --------
    >>> json_number(1.5), json_number(float("inf")), json_number(-math.inf)
    (1.5, 'inf', '-inf')
    >>> json_number(float("nan")) is None, json_number(3)
    (True, 3)
    """
    if x is None:
        return None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        x = float(x)
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise TypeError(f"json_number takes a real number or None, not {x!r}")
    if isinstance(x, int):
        return x
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return float(x)


def json_numbers(xs: Iterable[float]) -> list[float | int | str | None]:
    """:func:`json_number` of each value, as a list.

    Parameters
    ----------
    xs : iterable of float

    Returns
    -------
    list

    Examples
    --------
    >>> json_numbers([0.0, math.inf])
    [0.0, 'inf']
    """
    return [json_number(x) for x in xs]


def json_value(value: Any) -> Any:
    """Any nesting of dicts, lists, tuples, numpy arrays and scalars as JSON-ready data.

    Every float goes through :func:`json_number`; numpy integers become ints, arrays
    (nested) lists, dict keys strings; anything else is returned as it is.

    Parameters
    ----------
    value : object
        The data.

    Returns
    -------
    object
        The same structure, ready for ``json.dumps(..., allow_nan=False)``.

    Examples
    --------
    >>> json_value({"a": (1.5, math.inf), "b": np.array([[1.0, math.nan]]), 3: np.int64(2)})
    {'a': [1.5, 'inf'], 'b': [[1.0, None]], '3': 2}
    """
    if isinstance(value, dict):
        return {str(k): json_value(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return json_value(value.tolist())
    if isinstance(value, list | tuple):
        return [json_value(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return json_number(float(value))
    return value
