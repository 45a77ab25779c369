"""No traceback, no hang; one error style (issue 13 §3 and §4, the petrikit parts)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from petrikit.cli import main as petrikit_main
from petrikit.errors import QueryError
from petrikit.mcc.formulas import parse_properties
from petrikit.models import carry_printed
from petrikit.query import parse_query
from tests.conftest import shared_path

NS = 'xmlns="http://www.pnml.org/version-2009/grammar/pnml"'
PTNET = 'type="http://www.pnml.org/version-2009/grammar/ptnet"'


def _pnml(body: str) -> str:
    return f'<pnml {NS}><net id="n" {PTNET}><page id="g">{body}</page></net></pnml>'


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


def assert_clean(result, code: int) -> None:
    assert result.exit_code == code, (result.output, result.exception)
    assert "Traceback" not in result.stderr
    if code == 1:
        assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1


@pytest.mark.parametrize("body", ["", '<transition id="t"/>', '<transition id="t"/>'
                                  '<transition id="u"/>'])
def test_verify_a_net_without_places(runner, tmp_path, body):
    path = tmp_path / "n.pnml"
    path.write_text(_pnml(body))
    result = runner.invoke(petrikit_main, ["verify", str(path), "--json"])
    assert_clean(result, 0)
    data = json.loads(result.stdout)
    assert data["bounded"] is True and data["states"] == 1
    assert data["deadlock"] is (body == "")
    mcc = tmp_path / "m"
    mcc.mkdir()
    shutil.copy(path, mcc / "model.pnml")
    result = runner.invoke(petrikit_main, ["mcc", str(mcc), "-e", "ReachabilityDeadlock",
                                           "-e", "QuasiLiveness", "-e", "StateSpace"])
    assert_clean(result, 0)


@pytest.mark.parametrize("query", [
    "EF " + "(" * 500 + "P1 >= 1" + ")" * 500,
    "EF " + "not " * 500 + "P1 >= 1",
    "EF " + "(" * 5000,
    "EF P1 >= " + "-" * 3000 + "1",
])
def test_deeply_nested_queries_are_refused_in_one_line(runner, tmp_path, query):
    start = time.perf_counter()
    with pytest.raises(QueryError, match="nested more than 100 levels deep"):
        parse_query(query, carry_printed())
    assert time.perf_counter() - start < 1.0
    path = tmp_path / "n.pnml"
    path.write_bytes(runner.invoke(petrikit_main, ["export-model", "carry-printed"])
                     .stdout_bytes)
    result = runner.invoke(petrikit_main, ["verify", str(path), "-q", query])
    assert_clean(result, 1)
    assert len(result.stderr) < 300  # the query is quoted shortened


def test_a_query_nested_100_levels_still_parses():
    parse_query("EF " + "(" * 99 + "P1 >= 1" + ")" * 99, carry_printed())


@pytest.mark.parametrize("examination", ["LTLFireability", "LTLCardinality",
                                         "CTLFireability", "CTLCardinality"])
def test_ltl_and_ctl_do_not_compete(runner, examination):
    model = str(shared_path("mcc", "Dekker-PT-010"))
    result = runner.invoke(petrikit_main, ["mcc", model, "-e", examination])
    assert_clean(result, 0)
    assert result.stdout == "DO_NOT_COMPETE\n"
    result = runner.invoke(petrikit_main, ["mcc", model, "-e", examination, "--json"])
    assert json.loads(result.stdout)[0]["competes"] is False


def test_one_bad_formula_answers_cannot_compute_and_the_rest_are_answered(runner, tmp_path):
    src = shared_path("mcc", "Dekker-PT-010")
    for name in ("model.pnml", "ReachabilityCardinality.xml"):
        shutil.copy(src / name, tmp_path / name)
    args = ["-e", "ReachabilityCardinality", "--max-states", "100000"]
    good = runner.invoke(petrikit_main, ["mcc", str(tmp_path), *args]).stdout.splitlines()
    xml = (tmp_path / "ReachabilityCardinality.xml").read_text()
    first = xml.index("<integer-le>")
    line = xml[:first].count("\n") + 1
    bad = xml[:first] + "<integer-lt>" + xml[first + 12:]
    close = bad.index("</integer-le>", first)
    bad = bad[:close] + "</integer-lt>" + bad[close + 13:]
    (tmp_path / "ReachabilityCardinality.xml").write_text(bad)
    result = runner.invoke(petrikit_main, ["mcc", str(tmp_path), *args])
    assert_clean(result, 0)
    lines = result.stdout.splitlines()
    assert len(lines) == len(good) == 16
    assert lines[0] == "FORMULA Dekker-PT-010-ReachabilityCardinality-00 CANNOT_COMPUTE"
    assert lines[1:] == good[1:]
    assert result.stderr == (
        f"warning: {tmp_path / 'ReachabilityCardinality.xml'}:{line}: property "
        "'Dekker-PT-010-ReachabilityCardinality-00': unsupported state formula "
        "<integer-lt>\n")


@pytest.mark.parametrize(("xml", "expected"), [
    ("<property-set><property>", r"^f\.xml:1: malformed XML: no element found \(column 24\)$"),
    ('<property-set xmlns="http://mcc.lip6.fr/">\n<property><id>a</id>\n<formula>'
     "<exists-path><finally>\n<integer-le><integer-constant>x</integer-constant>"
     "<tokens-count><place>p</place></tokens-count></integer-le></finally></exists-path>"
     "</formula></property></property-set>",
     r"^f\.xml:4: property 'a': integer-constant 'x' is not an integer$"),
    ('<property-set>\n\n<oops/></property-set>',
     r"^f\.xml:3: unexpected <oops> in <property-set>$"),
])
def test_formula_xml_errors_name_file_line_and_element_once(xml, expected):
    with pytest.raises(QueryError, match=expected) as info:
        parse_properties(xml, "f.xml")
    message = str(info.value)
    assert "Element" not in message and "0x" not in message
    assert message.count("line") == 0  # the line is the "f.xml:N:" prefix, written once


def test_a_formula_nested_deeper_than_the_reader_goes_is_refused():
    body = "<negation>" * 2000 + "<true/>" + "</negation>" * 2000
    xml = (f'<property-set><property><id>a</id><formula><exists-path><finally>{body}'
           "</finally></exists-path></formula></property></property-set>")
    with pytest.raises(QueryError, match="nested more than 100 levels deep"):
        parse_properties(xml, "f.xml")
    (prop,) = parse_properties(xml, "f.xml", strict=False)
    assert prop.formula is None and "nested more than 100" in prop.error


def test_a_broken_pipe_ends_quietly():
    model = str(shared_path("mcc", "Dekker-PT-010"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "petrikit.cli", "mcc", model, "-e", "ReachabilityDeadlock",
         "-e", "StateSpace", "--max-states", "1000", "--engine", "explicit"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first line is written
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0
    # nothing but the note that the 1000-state exploration was partial (no traceback)
    assert stderr == "note: exploration stopped (state_limit) after 1000 states and 4145 edges\n"


def test_dash_reads_the_net_from_stdin(runner):
    pnml = runner.invoke(petrikit_main, ["export-model", "carry-printed"]).stdout_bytes
    result = runner.invoke(petrikit_main, ["verify", "-", "--json"], input=pnml)
    assert_clean(result, 0)
    assert json.loads(result.stdout)["states"] == 10
    result = runner.invoke(petrikit_main, ["mcc", "-", "-e", "ReachabilityDeadlock"],
                           input=pnml)
    assert_clean(result, 0)
    assert result.stdout.startswith("FORMULA ReachabilityDeadlock TRUE")
    result = runner.invoke(petrikit_main, ["verify", "-"], input=b"<pnml")
    assert_clean(result, 1)
    assert result.stderr.startswith("error: <stdin>:1: malformed XML")


@pytest.mark.parametrize(("args", "code"), [
    (["verify", "/nonexistent.pnml"], 1),
    (["mcc", "/nonexistent", "-e", "OneSafe"], 1),
    (["export-model", "nope"], 1),
    (["mcc", "-", "-e", "NoSuchExamination"], 1),
    (["verify", "--max-seconds", "0", "x"], 2),
    (["verify", "--max-states", "-1", "x"], 2),
    (["mcc", "--no-such-option"], 2),
])
def test_errors_in_one_style(runner, args, code):
    pnml = runner.invoke(petrikit_main, ["export-model", "carry-printed"]).stdout_bytes
    result = runner.invoke(petrikit_main, args, input=pnml)
    assert_clean(result, code)
    if code == 2:
        assert "Error:" in result.stderr  # click's usage message
