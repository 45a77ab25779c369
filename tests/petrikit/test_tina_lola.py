"""The TINA ``.net`` and LoLA formats: round trips on every MCC model and on random nets,
one-line errors with file and line for bad files, and the CLI's convert and load paths."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from petrikit.cli import main as petrikit_main
from petrikit.errors import NetDefinitionError, PNMLError
from petrikit.lola import lola_name, parse_lola, read_lola, write_lola
from petrikit.net import NetBuilder, PetriNet
from petrikit.pnml import read_pnml, write_pnml
from petrikit.tina import parse_tina, read_tina, tina_name, write_tina
from tests.conftest import SHARED, shared_path
from tests.petrikit.strategies import names, nets

# "<missing>" makes the test fail through shared_path when ../shared/mcc is not there,
# rather than pytest skipping an empty parameter list.
MODELS = sorted(p.name for p in (SHARED / "mcc").glob("*-PT-*")) or ["<missing>"]


def _same_net(a: PetriNet, b: PetriNet) -> None:
    assert a.place_ids == b.place_ids
    assert a.transition_ids == b.transition_ids
    np.testing.assert_array_equal(a.pre, b.pre)
    np.testing.assert_array_equal(a.post, b.post)
    np.testing.assert_array_equal(a.initial_marking, b.initial_marking)
    assert a == b


# -- every MCC model ---------------------------------------------------------------------
@pytest.mark.parametrize("model", MODELS)
def test_mcc_model_round_trips_through_tina(model):
    net = read_pnml(shared_path("mcc", model, "model.pnml"))
    back = parse_tina(write_tina(net), f"{model}.net")
    _same_net(back, net)
    # TINA keeps labels and the net's name, so the names come back too.
    assert back.place_names == net.place_names
    assert back.transition_names == net.transition_names
    assert back.name == net.name


@pytest.mark.parametrize("model", MODELS)
def test_mcc_model_round_trips_through_lola(model):
    net = read_pnml(shared_path("mcc", model, "model.pnml"))
    _same_net(parse_lola(write_lola(net), f"{model}.lola"), net)


def test_all_mcc_round_trips_take_under_ten_seconds():
    # Measured on the 2-core VM: 0.10-0.13 s (TINA) and 0.19-0.34 s (LoLA) for all 26 models,
    # PNML reading aside; the bound leaves room for a loaded machine.
    shared_path("mcc")
    models = [read_pnml(shared_path("mcc", m, "model.pnml")) for m in MODELS]
    assert len(models) == 26
    start = time.perf_counter()
    for net in models:
        assert parse_tina(write_tina(net)) == net
        assert parse_lola(write_lola(net)) == net
    assert time.perf_counter() - start < 10.0


def test_mcc_ids_that_are_no_tina_aname_are_braced():
    net = read_pnml(shared_path("mcc", "BridgeAndVehicles-PT-V04P05N02", "model.pnml"))
    text = write_tina(net)
    # The net's name has hyphens, which an ANAME cannot hold.
    assert text.splitlines()[0] == "net {BridgeAndVehicles-PT-V04P05N02}"


# -- random nets --------------------------------------------------------------------------
# Characters that each format treats specially, keywords of both, and plain letters.
_ID_ALPHABET = "ab_'-,;:(){}%*?!#/\\ \té0"
_SPECIAL_IDS = ["PLACE", "MARKING", "TRANSITION", "CONSUME", "PRODUCE", "SAFE", "FAIR",
                "pl", "tr", "net", "->", "/*", "*/", "12", "{}", "%41", "#x", "w"]
ids = st.one_of(st.text(alphabet=_ID_ALPHABET, min_size=1, max_size=6),
                st.sampled_from(_SPECIAL_IDS))


@st.composite
def tricky_nets(draw) -> PetriNet:
    """A small random net whose ids and names are drawn to need escaping."""
    base = draw(nets(with_names=True))
    all_ids = draw(st.lists(ids, min_size=base.n_places + base.n_transitions,
                            max_size=base.n_places + base.n_transitions, unique=True))
    return PetriNet(
        place_ids=tuple(all_ids[: base.n_places]),
        transition_ids=tuple(all_ids[base.n_places:]),
        pre=base.pre, post=base.post, initial_marking=base.initial_marking,
        place_names=base.place_names, transition_names=base.transition_names,
        name=draw(names),
    )


@given(tricky_nets())
def test_random_net_round_trips_through_tina(net):
    text = write_tina(net)
    back = parse_tina(text)
    _same_net(back, net)
    assert (back.place_names, back.transition_names, back.name) == (
        net.place_names, net.transition_names, net.name)
    assert write_tina(back) == text


@given(tricky_nets())
def test_random_net_round_trips_through_lola(net):
    text = write_lola(net)
    back = parse_lola(text, name=net.name)  # LoLA has no net name: it is given
    _same_net(back, net)
    assert write_lola(back) == text


@given(st.text(min_size=1, max_size=8).filter(lambda s: "\n" not in s and "\r" not in s))
def test_any_id_without_a_line_break_survives_both_escapes(node_id):
    net = NetBuilder("n").place(node_id, tokens=2).transition(
        "t" if node_id != "t" else "u", inputs={node_id: 3}).build()
    assert parse_tina(write_tina(net)) == net
    assert parse_lola(write_lola(net)) == net


def test_escaping_rules():
    assert tina_name("ok_1'") == "ok_1'"
    assert tina_name("a-b") == "{a-b}"
    assert tina_name("x{y}\\") == "{x\\{y\\}\\\\}"
    assert lola_name("a-b.c") == "a-b.c"
    assert lola_name("a b;c") == "a%20b%3Bc"
    assert lola_name("PLACE") == "%50LACE"
    assert lola_name("/*x") == "%2F*x"
    assert lola_name("100%") == "100%25"


def test_line_breaks_and_empty_ids_cannot_be_written():
    net = NetBuilder("n").place("a\nb").build()
    with pytest.raises(NetDefinitionError, match="line break"):
        write_tina(net)
    empty = PetriNet(("",), (), np.zeros((1, 0)), np.zeros((1, 0)), [0])
    with pytest.raises(NetDefinitionError, match="empty id"):
        write_lola(empty)


# -- what the readers accept beyond the writers' output ---------------------------------------
def test_tina_reader_takes_the_format_as_its_manual_writes_it():
    text = (
        "# a comment\n"
        "\n"
        "net {two words}\n"
        "tr t : fire [0,w[ p*2K {q r} -> s\n"
        "pl p (3M)\n"
        "pl s : {the end} t2*4 -> \n"
        "lb {q r} queue\n"
        "nt note1 1 {anything}\n"
    )
    net = parse_tina(text)
    assert net.name == "two words"
    assert net.place_ids == ("p", "q r", "s")
    assert net.transition_ids == ("t", "t2")
    assert net.pre[:, 0].tolist() == [2000, 1, 0]
    assert net.post[:, 0].tolist() == [0, 0, 1] and net.post[:, 1].tolist() == [0, 0, 4]
    assert net.initial_marking.tolist() == [3_000_000, 0, 0]
    assert net.place_names == ("p", "queue", "the end") and net.transition_names[0] == "fire"


def test_lola_reader_takes_comments_capacities_and_fairness():
    text = (
        "{ a comment } PLACE SAFE 1: a, b; SAFE: c; 17;\n"
        "/* a comment\n over lines */\n"
        "MARKING a: 1, 17: 2;\n"
        "TRANSITION t STRONG FAIR CONSUME a: 1, a: 2; PRODUCE c: 5;\n"
        "TRANSITION u CONSUME ; PRODUCE ;\n"
    )
    net = parse_lola(text, name="x")
    assert net.place_ids == ("a", "b", "c", "17") and net.transition_ids == ("t", "u")
    assert net.pre[:, 0].tolist() == [3, 0, 0, 0] and net.post[:, 0].tolist() == [0, 0, 5, 0]
    assert net.initial_marking.tolist() == [1, 0, 0, 2]


# -- bad files: one line, with file and line ---------------------------------------------------
TINA_ERRORS = [
    ("pl p\nplace q\n", "bad.net:2: unknown keyword 'place'; a declaration starts with net, "
     "pl, tr, lb, nt or pr"),
    ("pl p\ntr t p?-1 -> \n", "bad.net:2: inhibitor arc '?-' on place 'p' of transition 't' "
     "is not a P/T arc; petrikit reads P/T nets only"),
    ("tr t p?2 -> p\n", "bad.net:1: test (read) arc '?' on place 'p' of transition 't' is "
     "not a P/T arc; petrikit reads P/T nets only"),
    ("\n\ntr t p* -> q\n", "bad.net:3: missing weight after 'p*' (an integer such as 'p*2')"),
    ("pl p (1)\ntr t p -> q\npl p (2)\n", "bad.net:3: place 'p' is declared twice (first on "
     "line 1); petrikit reads one declaration per node"),
    ("tr t [2,3] p -> q\n", "bad.net:1: time interval '[2,3]' of transition 't' makes it a "
     "time Petri net; petrikit reads untimed P/T nets only (the default [0,w[ is accepted)"),
    ("tr t p -> q\npr t > u\n", "bad.net:2: priorities ('pr') are not P/T semantics; "
     "petrikit reads P/T nets only"),
    ("tr t {p -> q\n", "bad.net:1: a name opened with '{' is not closed by '}' on this line"),
    ("pl p (x)\n", "bad.net:1: the marking of place 'p' is 'x', not an unsigned integer "
     "(optionally followed by K or M)"),
    ("tr t p*0 -> q\n", "bad.net:1: the weight of the arc on 'p' is 0; it must be at least 1"),
    ("tr t p -> q\ntr q p -> \n", "bad.net:2: 'q' names both a place (line 1) and a "
     "transition; petrikit needs distinct ids"),
]

LOLA_ERRORS = [
    ("PLACE p;\nMARKING p: 1;\nTRANSITON t CONSUME p: 1; PRODUCE ;\n",
     "bad.lola:3: expected 'TRANSITION' or the end of the file, found 'TRANSITON'"),
    ("PLACE p, q;\nMARKING p: 1;\nTRANSITION t\n  CONSUME p;\n  PRODUCE q: 1;\n",
     "bad.lola:4: missing weight after 'p' in CONSUME of transition 't': write 'p: 1'"),
    ("PLACE p,\n  q,\n  p;\nMARKING ;\n",
     "bad.lola:3: place 'p' is declared twice (first on line 1)"),
    ("PLACE p;\nMARKING p: 1, p: 2;\n", "bad.lola:2: place 'p' is marked twice (first on line 2)"),
    ("PLACE p;\nMARKING q: 1;\n", "bad.lola:2: MARKING names 'q', which is no place of the net"),
    ("PLACE p;\nMARKING ;\nTRANSITION t CONSUME p: 0; PRODUCE ;\n",
     "bad.lola:3: the weight of the arc on 'p' is 0; it must be at least 1"),
    ("PLACE p(1);\n", "bad.lola:1: unexpected character '('"),
    ("place p;\n", "bad.lola:1: expected 'PLACE' at the start of the net, found 'place'"),
    ("PLACE p;\nMARKING ;\nTRANSITION p CONSUME ; PRODUCE ;\n",
     "bad.lola:3: transition 'p' has the id of a place (line 1); petrikit needs distinct ids"),
    ("PLACE p;\nMARKING p: 1\nTRANSITION t CONSUME ; PRODUCE ;\n",
     "bad.lola:3: expected ',' or ';' in MARKING, found 'TRANSITION'"),
]


@pytest.mark.parametrize(("text", "message"), TINA_ERRORS)
def test_bad_tina_file_gives_one_line_with_its_line_number(tmp_path, text, message):
    path = tmp_path / "bad.net"
    path.write_text(text)
    with pytest.raises(PNMLError) as info:
        read_tina(path)
    assert str(info.value) == f"{tmp_path}/{message}"
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(("text", "message"), LOLA_ERRORS)
def test_bad_lola_file_gives_one_line_with_its_line_number(tmp_path, text, message):
    path = tmp_path / "bad.lola"
    path.write_text(text)
    with pytest.raises(PNMLError) as info:
        read_lola(path)
    assert str(info.value) == f"{tmp_path}/{message}"
    assert "\n" not in str(info.value)


def test_a_file_that_is_not_utf8_names_the_line():
    with pytest.raises(PNMLError, match=r"^x\.net:2: byte 0xff is not UTF-8$"):
        parse_tina(b"pl p\npl \xff\n", "x.net")
    with pytest.raises(PNMLError, match=r"^x\.lola:1: byte 0xff is not UTF-8$"):
        parse_lola(b"PLACE \xff;", "x.lola")


def test_a_missing_file_is_one_error():
    with pytest.raises(PNMLError, match=r"nope\.net: cannot read the file: No such file"):
        read_tina("nope.net")
    with pytest.raises(PNMLError, match=r"nope\.lola: cannot read the file: No such file"):
        read_lola("nope.lola")


# -- the command line ---------------------------------------------------------------------------
@pytest.fixture
def runner():
    return CliRunner()


def test_convert_pnml_to_tina_to_lola_to_pnml_keeps_the_net(runner, tmp_path):
    source = shared_path("mcc", "Kanban-PT-00005", "model.pnml")
    net = read_pnml(source)
    chain = [str(source), str(tmp_path / "k.net"), str(tmp_path / "k.lola"),
             str(tmp_path / "k.pnml")]
    for src, dst in zip(chain, chain[1:], strict=False):
        result = runner.invoke(petrikit_main, ["convert", src, dst])
        assert result.exit_code == 0, result.output
        assert result.stdout == ""
    assert read_tina(chain[1]) == net and read_lola(chain[2]) == net
    assert read_pnml(chain[3]) == net
    assert result.stderr == f"{chain[3]}: 16 places, 16 transitions, 40 arcs (PNML)\n"


def test_convert_json_and_stdout(runner, tmp_path):
    pnml = tmp_path / "n.pnml"
    net = NetBuilder("n").place("p", tokens=1).transition("t", inputs={"p": 2}).build()
    pnml.write_bytes(write_pnml(net))
    result = runner.invoke(petrikit_main, ["convert", str(pnml), str(tmp_path / "n.lola"),
                                           "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == {"in": str(pnml), "out": str(tmp_path / "n.lola"),
                                         "format": "LoLA", "places": 1, "transitions": 1,
                                         "arcs": 1}
    result = runner.invoke(petrikit_main, ["convert", str(pnml), "-", "--to", "net"])
    assert result.exit_code == 0, result.output
    assert result.stdout == "net n\npl p (1)\ntr t p*2 ->\n"
    result = runner.invoke(petrikit_main, ["convert", str(pnml), "-", "--to", "lola", "--json"])
    assert parse_lola(json.loads(result.stdout)["text"]) == net


def test_convert_errors_and_exit_codes(runner, tmp_path):
    bad = tmp_path / "bad.net"
    bad.write_text("tr t p?-1 -> q\n")
    result = runner.invoke(petrikit_main, ["convert", str(bad), str(tmp_path / "x.lola")])
    assert result.exit_code == 1
    assert result.stderr == (f"error: {bad}:1: inhibitor arc '?-' on place 'p' of transition "
                             "'t' is not a P/T arc; petrikit reads P/T nets only\n")
    assert not (tmp_path / "x.lola").exists()
    result = runner.invoke(petrikit_main, ["convert", str(bad), str(tmp_path / "x.txt")])
    assert result.exit_code == 1
    assert result.stderr == (f"error: {tmp_path / 'x.txt'}: cannot tell the format from the "
                             "suffix '.txt'; use one of .pnml, .net, .lola\n")
    result = runner.invoke(petrikit_main, ["convert", str(bad), "-"])
    assert result.exit_code == 2
    assert "writing to stdout ('-') needs --to pnml|net|lola" in result.stderr


@pytest.mark.parametrize("suffix", [".net", ".lola"])
def test_verify_loads_tina_and_lola_files(runner, tmp_path, suffix):
    source = shared_path("mcc", "Philosophers-PT-000005", "model.pnml")
    path = tmp_path / f"philosophers{suffix}"
    assert runner.invoke(petrikit_main, ["convert", str(source), str(path)]).exit_code == 0
    reports = []
    for file in (source, path):
        result = runner.invoke(petrikit_main, ["verify", str(file), "--json"])
        assert result.exit_code == 0, result.output
        reports.append(json.loads(result.stdout))
    assert reports[1]["states"] == reports[0]["states"] == 243
    assert reports[1]["deadlock"] == reports[0]["deadlock"]


def test_verify_of_a_bad_lola_file_is_one_error_line(runner, tmp_path):
    path = tmp_path / "bad.lola"
    path.write_text("PLACE p;\nMARKING p;\n")
    result = runner.invoke(petrikit_main, ["verify", str(path)])
    assert result.exit_code == 1
    assert result.stderr == (f"error: {path}:2: expected ':' after 'p' in MARKING (a token "
                             "count is needed), found ';'\n")


def test_read_by_suffix_matches_the_library(tmp_path):
    from petrikit.cli import read_net

    net = read_pnml(shared_path("mcc", "Philosophers-PT-000005", "model.pnml"))
    (tmp_path / "a.net").write_text(write_tina(net))
    (tmp_path / "a.lola").write_text(write_lola(net))
    assert read_net(str(tmp_path / "a.net")) == net
    assert read_net(str(tmp_path / "a.lola")) == net
    assert Path(tmp_path / "a.lola").stem == read_net(str(tmp_path / "a.lola")).name
