"""``eventplan stability`` and ``eventplan profile`` fuzzed (issue 13 §5): every argument vector,
however hostile, ends in an answer (exit 0, valid JSON without NaN or infinity) or one clear
line (exit 1, or 2 for usage); never an exception."""

from __future__ import annotations

import json
import math

from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from eventplan.cli import main

HOSTILE = ["nan", "inf", "-inf", "1e308", "-1e308", "1e300", "-1", "0", "-0", "1e-300", "",
           "abc", "1", "25", "0.5", "16"]
numbers = st.one_of(st.sampled_from(HOSTILE),
                    st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.floats(1e-6, 1e6).map(repr))
delays = st.one_of(st.sampled_from(["0", "1", "2", "3", "7", "20", "100", "-1", "1.5", "x", ""]),
                   st.integers(-5, 60).map(str))


def _no_nan(text: str) -> None:
    def refuse(constant: str) -> float:
        raise AssertionError(f"JSON holds {constant}")

    json.loads(text, parse_constant=refuse)


def _check(result) -> None:
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        repr(result.exception))
    assert result.exit_code in (0, 1, 2), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 1:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr


def _options(draw, names: list[str]) -> list[str]:
    args: list[str] = []
    for name in names:
        if draw(st.booleans()):
            args += [name, draw(numbers)]
    return args


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_stability_command_never_fails_uncleanly(data):
    args = ["--kp", data.draw(numbers), "--kv", data.draw(numbers)]
    args += _options(data.draw, ["--period", "--length", "--v-max", "--a-max", "--u-max",
                                 "--k0", "--k1", "--k2", "--mass"])
    if data.draw(st.booleans()):
        args += ["--delay", data.draw(delays)]
    result = CliRunner().invoke(main, ["stability", *args, "--json"])
    _check(result)
    if result.exit_code == 0:
        _no_nan(result.stdout)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_profile_command_never_fails_uncleanly(data):
    args = ["--length", data.draw(numbers), "--v-max", data.draw(numbers), "--a-max",
            data.draw(numbers)]
    bound = data.draw(st.sampled_from(["--u-max", "--j-max"]))
    args += [bound, data.draw(numbers)]
    if bound == "--u-max" and data.draw(st.booleans()):
        args += [data.draw(st.sampled_from(["--w0", "--delta", "--bias"])), data.draw(numbers)]
    result = CliRunner().invoke(main, ["profile", *args, "--json"])
    _check(result)
    if result.exit_code == 0:
        _no_nan(result.stdout)
        assert math.isfinite(json.loads(result.stdout)["w_peak"])
