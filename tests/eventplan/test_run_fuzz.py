"""``eventplan run`` fuzzed (issue 13 §5): every argument vector, however hostile, ends in an
answer (exit 0, strict JSON) or one clear line (exit 1, or 2 for usage); never an exception,
and within a wall-clock bound (the simulated time is held to a few seconds)."""

from __future__ import annotations

import json
import time

import pytest
from click.testing import CliRunner
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from eventplan.cli import main

HOSTILE = ["nan", "inf", "-inf", "1e308", "-1", "0", "", "abc", "1", "2.5", "\u00a0", "x" * 500]
numbers = st.one_of(st.sampled_from(HOSTILE), st.floats(allow_nan=True).map(repr),
                    st.integers(-10, 10).map(str))
blocks = st.one_of(
    st.sampled_from(["1:forearm:1:0.5", "2:wrist:0.6:1", "1:upper_arm:2:0", ":::", "1:forearm",
                     "3:forearm:1:1", "1:knee:1:1", "1:forearm:nan:1", "1:forearm:1:inf", ""]),
    st.builds(lambda a, l, s, d: f"{a}:{l}:{s}:{d}", numbers, st.sampled_from(
        ["forearm", "wrist", "upper_arm", "", "x"]), numbers, numbers))
WALL_BOUND_S = 60.0


def _strict(text: str) -> dict:
    def refuse(constant: str) -> float:
        raise AssertionError(f"JSON holds {constant}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.sim
@pytest.mark.slow
@settings(max_examples=20, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(st.data())
def test_run_never_fails_uncleanly(data):
    # mostly valid values, so that most vectors get past click to the command itself
    args = ["--max-time", data.draw(st.sampled_from(["1", "2", "1.5", "2", "1", "0", "nan"]))]
    for name, values in (
            ("--scenario", st.sampled_from(["nominal", "block-free", "nominal", "x", ""])),
            ("--controller", st.sampled_from(["event", "time", "event", "both"])),
            ("--workpieces", st.one_of(st.sampled_from(["1", "2", "3"]), numbers)),
            ("--seed", st.one_of(st.sampled_from(["0", "7"]), numbers)),
            ("--task", st.sampled_from(["carry", "carry", "/nonexistent", "", "."]))):
        if data.draw(st.integers(0, 3)) == 0:
            args += [name, data.draw(values)]
    for _ in range(data.draw(st.integers(0, 2))):
        args += ["--block", data.draw(blocks)]
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["run", *args, "--json"])
    assert time.perf_counter() - start < WALL_BOUND_S
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        args, repr(result.exception))
    assert result.exit_code in (0, 1, 2), (args, result.output)
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        assert set(_strict(result.stdout)) >= {"status", "success", "events", "blocks"}
    elif result.exit_code == 1:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (args, result.stderr)
