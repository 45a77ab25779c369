"""Fuzzed, so it stays that way (issue 13 §5, the petrikit parts).

* Random argument vectors of ``petrikit verify``, ``mcc`` and ``export-model`` (each option's
  domain plus NaN, ±inf, 1e308, negative, empty and huge strings): the exit code is 0, 1 or
  2, stderr has no traceback, ``--json`` prints strict JSON, and each run ends within a
  wall-clock bound.
* Mutated contest files (``../shared/mcc``) through the PNML and formula readers: a clean
  refusal (one line, no Python repr) or a result equal to the original's.

Example counts are bounded so that each test takes a few seconds.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from petrikit.cli import main as petrikit_main
from petrikit.errors import PNMLError, QueryError
from petrikit.mcc.examinations import EXAMINATIONS, NOT_COMPETING
from petrikit.mcc.formulas import parse_properties
from petrikit.pnml import parse_pnml
from tests.conftest import shared_path

WALL_S = 30.0
"""Longest one fuzzed command may run [s] (the slowest seen here is about 3 s)."""

HOSTILE = ["nan", "NaN", "inf", "-inf", "+inf", "1e308", "-1e308", "-1", "0", "", " ",
           "1e-300", "x" * 5000, "\u00e9\u2603", "--", "-", "9" * 400]


def _no_nan(text: str) -> None:
    raise ValueError(f"non-strict JSON constant {text}")


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """A carry-printed model folder holding Dekker's formula files (unknown names)."""
    root = tmp_path_factory.mktemp("fuzz")
    runner = CliRunner()
    model = root / "carry"
    model.mkdir()
    pnml = runner.invoke(petrikit_main, ["export-model", "carry-printed"]).stdout_bytes
    (model / "model.pnml").write_bytes(pnml)
    (root / "carry.pnml").write_bytes(pnml)
    dekker = shared_path("mcc", "Dekker-PT-010")
    for name in ("ReachabilityCardinality.xml", "UpperBounds.xml"):
        shutil.copy(dekker / name, model / name)
    (root / "empty").mkdir()
    (root / "junk.pnml").write_text("<pnml><net")
    return root


def _limits() -> st.SearchStrategy[list[str]]:
    value = st.one_of(st.sampled_from(["1", "10", "1000", "2", "0.5", "3"]),
                      st.sampled_from(HOSTILE), st.integers(-5, 10**12).map(str))
    option = st.sampled_from(["--max-states", "--max-memory", "--max-seconds"])
    return st.lists(st.tuples(option, value), max_size=3).map(
        lambda pairs: [x for pair in pairs for x in pair])


def _argv(workdir: Path) -> st.SearchStrategy[list[str]]:
    paths = st.sampled_from([str(workdir / "carry.pnml"), str(workdir / "junk.pnml"),
                             str(workdir / "missing.pnml"), str(workdir / "empty"),
                             str(workdir / "carry"), "-", ""] + HOSTILE[-4:])
    queries = st.sampled_from(["EF P1 >= 1", "AG P0 + P1 <= 1", "EF P1 <=", "EF Pz = 1",
                               "EF " + "(" * 300, "AG not not true", ""] + HOSTILE)
    query_opts = st.lists(queries, max_size=2).map(lambda qs: [x for q in qs for x in ("-q", q)])
    flags = st.lists(st.sampled_from(["--json", "--bogus", "-h"]), max_size=2, unique=True)
    dot = st.sampled_from([[], ["--dot", str(workdir / "out.dot")],
                           ["--dot", str(workdir / "no" / "such" / "dir.dot")], ["--dot"]])
    verify = st.builds(lambda p, q, f, d, lim: ["verify", p, *q, *f, *d, *lim],
                       paths, query_opts, flags, dot, _limits())
    exams = st.lists(st.sampled_from([*EXAMINATIONS, *NOT_COMPETING, "Nope", ""] + HOSTILE),
                     max_size=3).map(lambda es: [x for e in es for x in ("-e", e)])
    mcc = st.builds(lambda p, e, f, lim: ["mcc", p, *e, *f, *lim],
                    st.sampled_from([str(workdir / "carry"), str(workdir / "empty"),
                                     str(workdir / "missing"), "-", ""]), exams, flags,
                    _limits())
    export = st.builds(lambda n, f: ["export-model", n, *f],
                       st.sampled_from(["carry-printed", "carry-feedback", "carry-no-feedback",
                                        "nope"] + HOSTILE), flags)
    return st.one_of(verify, mcc, export)


def _run(argv: list[str], stdin: bytes) -> None:
    start = time.perf_counter()
    result = CliRunner().invoke(petrikit_main, argv, input=stdin)
    elapsed = time.perf_counter() - start
    assert elapsed < WALL_S, (argv, elapsed)
    assert result.exit_code in (0, 1, 2), (argv, result.output)
    # CliRunner keeps any exception that was not a SystemExit: that is a traceback.
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        argv, repr(result.exception))
    assert "Traceback" not in result.stderr, argv
    if result.exit_code == 1:
        assert result.stderr.startswith("error: ") or "warning: " in result.stderr, argv
    if result.exit_code == 0 and "--json" in argv and "-h" not in argv:
        json.loads(result.stdout, parse_constant=_no_nan)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_fuzzed_command_lines_end_cleanly(workdir, data):
    argv = data.draw(_argv(workdir))
    _run(argv, (workdir / "carry.pnml").read_bytes())


# -- readers -----------------------------------------------------------------

MODELS = ["Dekker-PT-010", "CSRepetitions-PT-02", "FMS-PT-00002"]
BREAKERS = ["<", "&", "</x>", "<!ENTITY a 'b'>", "\x00", "]]>", "<a", "&#0;"]
NUMBERS = ["-1", "1e3", "9" * 30, "nan", "0x1", "1.5", "x", "\u0661"]


def _mutate(data, text: str) -> tuple[str, bool]:
    """A mutated text, and whether the mutation leaves the document's meaning unchanged."""
    kind = data.draw(st.sampled_from(["insert", "truncate", "space", "number"]))
    if kind == "insert":
        at = data.draw(st.integers(0, len(text)))
        return text[:at] + data.draw(st.sampled_from(BREAKERS)) + text[at:], False
    if kind == "truncate":
        at = data.draw(st.integers(0, len(text) - 1))
        return text[:at], not text[at:].strip()
    gaps = [i + 1 for i in range(len(text) - 1) if text[i] == ">" and text[i + 1] in "<\n "]
    if kind == "space" and gaps:
        at = data.draw(st.sampled_from(gaps))
        return text[:at] + data.draw(st.sampled_from([" ", "\n", "\t", "  \n "])) + text[at:], True
    starts = [i for i in range(len(text)) if text.startswith("<text>", i)
              or text.startswith("<integer-constant>", i)]
    if not starts:
        return text, True
    at = data.draw(st.sampled_from(starts))
    open_end = text.index(">", at) + 1
    close = text.index("<", open_end)
    return text[:open_end] + data.draw(st.sampled_from(NUMBERS)) + text[close:], False


def _clean(message: str) -> None:
    assert "\n" not in message and "Traceback" not in message
    assert "<Element" not in message and " at 0x" not in message


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_pnml_is_refused_cleanly_or_reads_as_the_original(data):
    model = data.draw(st.sampled_from(MODELS))
    text = shared_path("mcc", model, "model.pnml").read_text()
    original = parse_pnml(text, model)
    mutated, same = _mutate(data, text)
    try:
        net = parse_pnml(mutated, model)
    except PNMLError as err:
        _clean(str(err))
        assert str(err).startswith(model)
        return
    if same:
        assert net == original
    else:
        # A mutation that still reads (inside a comment, say) changed nothing.
        assert net == original, mutated[:200]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_formula_files_are_refused_cleanly_or_read_as_the_original(data):
    model = data.draw(st.sampled_from(MODELS))
    name = data.draw(st.sampled_from(["ReachabilityCardinality.xml",
                                      "ReachabilityFireability.xml", "UpperBounds.xml"]))
    text = shared_path("mcc", model, name).read_text()
    original = parse_properties(text, name)
    mutated, _ = _mutate(data, text)
    try:
        props = parse_properties(mutated, name)
    except QueryError as err:
        _clean(str(err))
        assert str(err).startswith(name)
        lenient = None
    else:
        assert props == original
        return
    # Lenient reading: the same refusal for the file, or one entry per property with the
    # bad ones saying why and the good ones equal to the original.
    try:
        lenient = parse_properties(mutated, name, strict=False)
    except QueryError as err:
        _clean(str(err))
        return
    assert len(lenient) <= len(original)
    by_id = {p.id: p for p in original}
    for prop in lenient:
        if prop.formula is None:
            _clean(prop.error)
        elif prop.id in by_id:
            assert prop == by_id[prop.id]
