"""``eventplan profile``: exit codes, exact error texts, JSON keys, plot and CasADi check."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from eventplan.cli import main
from eventplan.commands.profile import profile_command
from trajgen.profile import plan_profile
from trajgen.regularisation import StartSpeed

BASE = ["--length", "10", "--v-max", "2", "--a-max", "1"]


def run(args):
    return CliRunner().invoke(profile_command, args)


def test_registered_under_eventplan():
    result = CliRunner().invoke(main, ["profile", "--help"])
    assert result.exit_code == 0
    assert "--check-casadi" in result.output and "--j-max" in result.output


def test_json_is_the_profiles_to_dict():
    result = run([*BASE, "--u-max", "1", "--w0", "0.01", "--json"])
    assert result.exit_code == 0, result.output
    rec = json.loads(result.output)
    expected = plan_profile(10, 2, 1, 1, regularisation=StartSpeed(0.01)).to_dict()
    assert rec == expected
    for key in ("case", "switch_points", "arc_times", "duration_s", "length_m", "a_peak",
                "w_peak"):
        assert key in rec
    assert rec["case"] == "A" and len(rec["switch_points"]) == 6


def test_unregularised_duration_is_inf_in_json_and_in_the_table():
    result = run([*BASE, "--u-max", "1", "--json"])
    assert result.exit_code == 0
    rec = json.loads(result.output)
    assert rec["duration_s"] == "inf" and rec["status"] == "divergent"
    table = run([*BASE, "--u-max", "1"])
    assert table.exit_code == 0
    assert "duration inf s" in table.output and table.output.startswith("case A  status divergent")


def test_jerk_limited_duration_is_finite():
    rec = json.loads(run([*BASE, "--j-max", "1", "--json"]).output)
    assert rec["bound"] == "jerk" and rec["duration_s"] == 8.0


@pytest.mark.parametrize("reg", [["--delta", "0.001"], ["--bias", "0.05"]])
def test_other_regularisations(reg):
    rec = json.loads(run([*BASE, "--u-max", "1", *reg, "--json"]).output)
    assert rec["status"] == "ok" and rec["duration_s"] > 0


@pytest.mark.parametrize(("args", "message"), [
    (BASE, "Error: give exactly one of --u-max and --j-max"),
    ([*BASE, "--u-max", "1", "--j-max", "1"], "Error: give exactly one of --u-max and --j-max"),
    ([*BASE, "--u-max", "1", "--w0", "0.1", "--delta", "0.1"],
     "Error: --w0 and --delta exclude each other: give at most one regularisation"),
    ([*BASE, "--j-max", "1", "--bias", "0.1"],
     "Error: --bias applies to --u-max profiles; a jerk-limited profile reaches rest in "
     "finite time without one"),
    ([*BASE, "--j-max", "1", "--check-casadi"], "Error: --check-casadi applies to --u-max "
                                                "profiles"),
])
def test_bad_usage_exits_2(args, message):
    result = run(args)
    assert result.exit_code == 2
    assert message in result.output


@pytest.mark.parametrize(("args", "message"), [
    (["--length", "-1", "--v-max", "2", "--a-max", "1", "--u-max", "1"],
     "error: path length L = -1.0 [m] should be a finite number larger than zero\n"),
    ([*BASE, "--u-max", "1", "--w0", "9"],
     "error: start/stop squared speed w0 = 9.0 [m^2/s^2] should be at most w_max = "
     "v_max^2 = 4.0\n"),
    ([*BASE, "--u-max", "1", "--delta", "0"],
     "error: truncation delta = 0.0 [m] should be a finite number larger than zero\n"),
])
def test_bad_input_exits_1_with_the_rule(args, message):
    result = run(args)
    assert result.exit_code == 1
    assert result.output == message


def test_plot_writes_a_png(tmp_path):
    out = tmp_path / "profile.png"
    result = CliRunner().invoke(profile_command, [*BASE, "--u-max", "1", "--bias", "0.1",
                                                  "--plot", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.casadi
def test_check_casadi_reports_numerical_switch_points():
    result = run([*BASE, "--u-max", "1", "--w0", "0.01", "--check-casadi", "--json"])
    assert result.exit_code == 0, result.output
    check = json.loads(result.output)["casadi"]
    assert len(check["switch_points"]) == 6
    assert check["max_switch_deviation"] < check["grid_step"]
    text = run([*BASE, "--u-max", "1", "--check-casadi"]).output
    assert "CasADi (epsilon = 0.004, N = 200" in text and "largest deviation" in text


def test_plot_without_a_suffix_names_the_file_it_writes(tmp_path):
    out = tmp_path / "p2"
    result = run([*BASE, "--u-max", "1", "--plot", str(out)])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "p2.png").exists() and not out.exists()
    assert f"figure written to {out}.png" in result.output


@pytest.mark.parametrize(("plot", "message"), [
    ("no/such/folder/p.png", "No such file or directory"),
    ("p.qqq", "cannot write plot"),
])
def test_a_plot_that_cannot_be_written_is_one_line(tmp_path, plot, message):
    result = run([*BASE, "--u-max", "1", "--plot", str(tmp_path / plot)])
    assert result.exit_code == 1
    lines = result.output.strip().splitlines()
    assert lines[-1].startswith("error: ") and message in lines[-1]
    assert "Traceback" not in result.output


def test_limits_beyond_floating_point_are_refused_in_one_line():
    result = run(["--length", "1e300", "--v-max", "1e300", "--a-max", "1e300", "--u-max",
                  "1e300", "--json"])
    assert result.exit_code == 1
    assert result.output == ("error: path length L = 1e+300 [m] should be between 1e-100 and "
                             "1e+100 (the range the planner computes in floating point; use "
                             "other units)\n")


@pytest.mark.casadi
def test_check_casadi_honours_its_time_limit():
    result = run([*BASE, "--u-max", "1", "--check-casadi", "--intervals", "20000",
                  "--max-seconds", "0.2"])
    assert result.exit_code == 1
    assert result.output.startswith("error: CasADi/ipopt did not solve")
    assert "Maximum_WallTime_Exceeded" in result.output
