"""``eventplan sim`` and ``eventplan demo`` fuzzed (issue 13 §5): every argument vector ends in
an answer (exit 0, strict JSON) or one clear line (exit 1, or 2 for usage), within a bound."""

from __future__ import annotations

import json
import time

import pytest
from click.testing import CliRunner
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from eventplan.cli import main

HOSTILE = ["nan", "inf", "-inf", "1e308", "-1", "0", "", "abc", "0.2", "1", "\u00a0"]
numbers = st.one_of(st.sampled_from(HOSTILE), st.floats(allow_nan=True).map(repr))
WALL_BOUND_S = 60.0


def _strict(text: str) -> dict:
    def refuse(constant: str) -> float:
        raise AssertionError(f"JSON holds {constant}")

    return json.loads(text, parse_constant=refuse)


def _check(args, result, elapsed_s) -> None:
    assert elapsed_s < WALL_BOUND_S
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        args, repr(result.exception))
    assert result.exit_code in (0, 1, 2), (args, result.output)
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        _strict(result.stdout)
    elif result.exit_code == 1:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (args, result.stderr)


@pytest.mark.sim
@settings(max_examples=15, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(data=st.data())
def test_sim_never_fails_uncleanly(tmp_path_factory, data):
    duration = data.draw(st.one_of(st.sampled_from(["0.2", "0.5", "0.05"]), numbers))
    args = ["--duration", duration]
    if data.draw(st.booleans()):
        args += ["--seed", data.draw(st.one_of(st.sampled_from(["0", "3"]), numbers))]
    if data.draw(st.booleans()):
        args.append("--no-stick")
    if data.draw(st.booleans()):
        folder = tmp_path_factory.mktemp("log")
        args += ["--log", data.draw(st.sampled_from([str(folder / "log.npz"), str(folder),
                                                     "/no/such/dir/log.npz", ""]))]
    if data.draw(st.booleans()):
        args += ["--scenario", data.draw(st.sampled_from(["hold", "fly", ""]))]
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["sim", *args, "--json"])
    _check(args, result, time.perf_counter() - start)


@settings(max_examples=15, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(report=st.sampled_from(["report", "", "/dev/null/x", ".", "r" * 300]),
       json_flag=st.booleans())
def test_demo_nets_never_fail_uncleanly(report, json_flag):
    args = ["--nets-only", "--report", report] + (["--json"] if json_flag else [])
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["demo", *args])
    elapsed = time.perf_counter() - start
    assert result.exit_code == 0, (args, result.output)
    assert elapsed < WALL_BOUND_S
    if json_flag:
        assert _strict(result.stdout)["as_spec_requires"] is True
