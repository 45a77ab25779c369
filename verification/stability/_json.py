"""JSON helpers shared by the results' ``to_dict`` (floats by ``trajgen.serialise``)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from trajgen.serialise import json_number, json_value


def json_poles(zs: Iterable[complex]) -> list[list[float | int | str | None]]:
    """Complex numbers as ``[re, im]`` pairs."""
    return [[json_number(float(z.real)), json_number(float(z.imag))] for z in zs]


def json_array(x: np.ndarray) -> list:
    """An array of floats as (nested) lists, each float by ``json_number``."""
    arr = np.asarray(x, dtype=float)
    return json_value(arr.reshape(1) if arr.ndim == 0 else arr)
