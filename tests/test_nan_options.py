"""NaN given to a numeric option is a usage error naming the option, in both command lines.

``click.FloatRange`` compares with its bounds, and every comparison with NaN is false, so
without :class:`petrikit.cli_params.FiniteFloatRange` these ran with a NaN time limit (``run
--max-time nan`` never stopped on time) or failed far from the option (``campaign
--connect-timeout nan`` raised a KeyError in dask, ``batch --timeout nan`` failed every task).
"""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from eventplan.cli import main as eventplan_main
from petrikit.cli import main as petrikit_main
from tests.conftest import shared_path

EVENTPLAN_OPTIONS = [
    ["run", "--max-time", "nan"],
    ["run", "--campaign-seed", "1", "--campaign-index", "0", "--max-block", "nan"],
    ["campaign", "--runs", "1", "--connect-timeout", "nan"],
    ["campaign", "--runs", "1", "--max-time", "nan"],
    ["campaign", "--runs", "1", "--max-block", "nan"],
    ["profile", "--length", "1", "--max-seconds", "nan"],
    ["sim", "--duration", "nan"],
]


@pytest.mark.parametrize("args", EVENTPLAN_OPTIONS, ids=lambda a: " ".join(a))
def test_eventplan_refuses_nan(args):
    result = CliRunner().invoke(eventplan_main, [*args, "--json"])
    option = args[-2]
    assert result.exit_code == 2, result.output
    assert f"'{option}'" in result.stderr and "'nan' is not a number" in result.stderr


@pytest.mark.parametrize("command", ["mcc", "batch"])
def test_petrikit_refuses_nan(command):
    model = str(shared_path("mcc", "Dekker-PT-010"))
    option = "--max-seconds" if command == "mcc" else "--timeout"
    result = CliRunner().invoke(petrikit_main, [command, model, "-e", "StateSpace", option,
                                                "nan"])
    assert result.exit_code == 2, result.output
    assert f"'{option}'" in result.stderr and "'nan' is not a number" in result.stderr


def test_a_finite_value_still_passes():
    from petrikit.cli_params import FiniteFloatRange

    assert FiniteFloatRange(0.0, 1.0).convert("0.5", None, None) == 0.5
