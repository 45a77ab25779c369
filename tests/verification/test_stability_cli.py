"""``eventplan stability``: exit codes, exact error lines, JSON keys, the plot; and doctests."""

from __future__ import annotations

import doctest
import importlib
import json
import warnings

import pytest
from click.testing import CliRunner

from eventplan.cli import main
from verification.stability.report import DEFAULTS, analyse

GAINS = ["--kp", str(DEFAULTS["k_p"]), "--kv", str(DEFAULTS["k_v"])]


def _run(args):
    return CliRunner().invoke(main, ["stability", *args])


def test_json_has_the_keys_the_issue_lists_and_equals_the_api():
    result = _run([*GAINS, "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for section, keys in {
        "continuous": ["poles", "stable", "damping", "natural_frequency"],
        "discrete": ["poles", "stable", "gain_margin", "phase_margin_deg"],
        "event_based": ["kv_min", "goal_condition", "stable"],
        "stall": ["force_bound_event_based", "force_growth_time_based"],
    }.items():
        assert set(keys) <= set(data[section]), section
    api = json.loads(json.dumps(analyse(DEFAULTS["k_p"], DEFAULTS["k_v"]).to_dict()))
    assert data == api
    assert data["status"] == "stable" and data["discrete"]["stable"] is True
    assert data["event_based"]["kv_min"] == pytest.approx(4.0)


def test_an_unstable_verdict_still_exits_zero():
    result = _run(["--kp", "1e6", "--kv", "10", "--json"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["discrete"]["stable"] is False and data["discrete"]["gain_margin"] is None
    assert data["continuous"]["stable"] is True


def test_text_output_names_the_verdicts():
    result = _run([*GAINS, "--period", "0.002", "--delay", "2"])
    assert result.exit_code == 0
    assert "sampled (T=0.002 s, d=2): stable (Schur-Cohn: stable)" in result.stdout
    assert "kv_min 4 1/s (met)" in result.stdout


BASE = ["--kp", "1", "--kv", "2"]


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--kp", "-1", "--kv", "2"], "k_p = -1.0 [1/s^2]"
         " should be a finite number larger than or equal to zero"),
        (["--kp", "1", "--kv", "-2"], "k_v = -2.0 [1/s]"
         " should be a finite number larger than or equal to zero"),
        ([*BASE, "--period", "-0.1"], "period = -0.1 [s]"
         " should be a finite number larger than zero"),
        ([*BASE, "--delay", "1.5"],
         "delay '1.5' samples should be a non-negative integer number of samples"),
        ([*BASE, "--delay", "-1"], "delay -1 samples should be larger than or equal to zero"),
        ([*BASE, "--k0", "-0.5"], "k0 = -0.5 [m/s^2]"
         " should be a finite number larger than or equal to zero"),
    ],
)  # fmt: skip
def test_bad_input_exits_one_with_one_line(args, line):
    result = _run(args)
    assert result.exit_code == 1
    assert result.stderr.strip().splitlines() == [f"error: {line}"]
    assert "Traceback" not in result.output


def test_missing_gain_is_bad_usage():
    result = _run(["--kv", "3"])
    assert result.exit_code == 2
    assert "Missing option '--kp'" in result.stderr


def test_plot_writes_a_png(tmp_path):
    path = tmp_path / "region.png"
    result = _run([*GAINS, "--plot", str(path)])
    assert result.exit_code == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result.stderr.strip() == f"wrote {path}"


def test_plot_to_a_missing_folder_is_one_line(tmp_path):
    result = _run([*GAINS, "--plot", str(tmp_path / "no" / "such" / "r.png")])
    assert result.exit_code == 1
    assert len(result.stderr.strip().splitlines()) == 1
    assert result.stderr.startswith("error: cannot write plot")


@pytest.mark.parametrize(
    "module",
    [
        "continuous",
        "sampled",
        "path_tracking",
        "stall",
        "payload_error",
        "synchronised",
        "simulate",
        "report",
        "errors",
    ],
)
def test_docstring_examples(module):
    mod = importlib.import_module(f"verification.stability.{module}")
    failures, tried = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert tried > 0 and failures == 0


def test_every_verification_error_shares_one_root():
    from verification.errors import VerificationError
    from verification.robot.errors import RobotError
    from verification.sim.errors import SimError
    from verification.stability.errors import StabilityError

    for error in (RobotError, SimError, StabilityError):
        assert issubclass(error, VerificationError)


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--kp", "1e300", "--kv", "10"], "k_p = 1e+300 [1/s^2] should be at most 1e+12"),
        (["--kp", "25", "--kv", "1e300"], "k_v = 1e+300 [1/s] should be at most 1e+12"),
        ([*BASE, "--period", "1e300"], "period = 1e+300 [s] should be at most 1000"),
        ([*BASE, "--length", "1e300"], "path length L = 1e+300 [m] should be between"),
        ([*BASE, "--delay", "101"], "delay 101 samples should be at most 100"),
        ([*BASE, "--delay", "99999999999"], "delay 99999999999 samples should be at most 100"),
        ([*BASE, "--mass", "1e308"], "mass = 1e+308 [kg] should be at most 1e+12"),
    ],
)  # fmt: skip
def test_huge_values_are_one_line_not_an_overflow(args, line):
    result = _run([*args, "--json"])
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {line}")
    assert result.stdout == ""


def test_plot_without_a_suffix_names_the_file_it_writes(tmp_path):
    result = _run([*GAINS, "--plot", str(tmp_path / "r2")])
    assert result.exit_code == 0
    assert (tmp_path / "r2.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result.stderr.strip() == f"wrote {tmp_path / 'r2'}.png"


def test_a_large_delay_answers_with_the_numeric_schur_cohn_test():
    data = json.loads(_run([*GAINS, "--delay", "100", "--json"]).stdout)
    assert data["discrete"]["stable"] is True and data["discrete"]["stable_jury"] is True
    assert data["inputs"]["delay"] == 100


def test_the_largest_values_analysed_overflow_nowhere():
    from verification.stability.inputs import GAIN_MAX, MASS_MAX_KG

    big = [*(x for name in ("--kp", "--kv", "--k0", "--k1", "--k2") for x in (name, str(GAIN_MAX))),
           "--mass", str(MASS_MAX_KG), "--json"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = _run(big)
    assert result.exit_code == 0, result.output
    assert [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)] == []


def test_a_plot_at_a_large_delay_shades_by_schur_cohn_not_by_eigenvalues(tmp_path, monkeypatch):
    from verification.stability import sampled

    def no_eigenvalues(*args):
        raise AssertionError("an eigenvalue problem per grid point (O(d^3) each)")

    monkeypatch.setattr(sampled, "is_stable_eigen", no_eigenvalues)
    path = tmp_path / "d100.png"
    result = _run([*GAINS, "--delay", "100", "--plot", str(path)])
    assert result.exit_code == 0, result.output
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
