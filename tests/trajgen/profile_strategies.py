"""Hypothesis strategies for trajgen: limits and lengths over many decades."""

from __future__ import annotations

from hypothesis import strategies as st

from trajgen.regularisation import StartSpeed, Truncation, VelocityBias


def log_uniform(lo_exp: float, hi_exp: float) -> st.SearchStrategy[float]:
    """10**e for e uniform in [lo_exp, hi_exp]."""
    return st.floats(lo_exp, hi_exp, allow_nan=False).map(lambda e: float(10.0 ** e))


@st.composite
def limits(draw, decades: float = 2.0):
    """(length [m], v_max [m/s], a_max [m/s^2], u_max [1/s^2])."""
    return (
        draw(log_uniform(-decades, decades)),
        draw(log_uniform(-decades / 2, decades / 2)),
        draw(log_uniform(-decades / 2, decades / 2)),
        draw(log_uniform(-decades, decades)),
    )


@st.composite
def regularisations(draw, length: float, w_max: float, allow_none: bool = True):
    """None or one of the three regularisations, valid for the given length and w_max."""
    kinds = ["w0", "delta", "bias"] + (["none"] if allow_none else [])
    kind = draw(st.sampled_from(kinds))
    fraction = draw(log_uniform(-6, -0.5))
    if kind == "w0":
        return StartSpeed(fraction * w_max)
    if kind == "delta":
        return Truncation(fraction * length * 0.49)
    if kind == "bias":
        return VelocityBias(fraction * w_max ** 0.5)
    return None
