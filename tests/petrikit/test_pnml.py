"""PNML import and export: every MCC model, the traps, the errors, entity attacks, round trip."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from petrikit.errors import PNMLError
from petrikit.net import NetBuilder
from petrikit.pnml import (
    parse_pnml,
    parse_pnml_document,
    read_pnml,
    read_pnml_document,
    write_pnml,
    write_pnml_file,
)
from tests.petrikit.strategies import nets

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
MCC = SHARED / "mcc"
if not MCC.is_dir():  # never skip: the oracle suite is the point
    pytest.fail(f"{MCC} is missing: tests need ../shared beside the repository", pytrace=False)
MODELS = sorted(p.name for p in MCC.iterdir() if (p / "model.pnml").is_file())

HEAD = (
    '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">\n'
    '<net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="pg">\n'
)
TAIL = "\n</page></net></pnml>\n"


def doc(body: str) -> bytes:
    """A PNML document around a page body; line 3 is the first line of the body."""
    return (HEAD + body + TAIL).encode()


def test_the_mcc_set_is_complete():
    assert len(MODELS) == 26


@pytest.mark.parametrize("model", MODELS)
def test_mcc_model_imports_with_the_oracle_structure(model):
    oracle = json.loads((MCC / model / "oracle.json").read_text())
    document = read_pnml_document(MCC / model / "model.pnml")
    net, counts, features = document.net, oracle["net"], oracle["net_features"]
    assert net.n_places == counts["places"]
    assert net.n_transitions == counts["transitions"]
    assert document.n_arc_elements == counts["arcs"]
    # No parallel arcs in the set: every arc element is one matrix entry (self-loops give two).
    assert net.n_arcs == counts["arcs"]
    assert int(net.initial_marking.sum()) == features["initial_tokens"]
    assert int(np.count_nonzero(net.initial_marking)) == features["initially_marked_places"]
    assert int(max(net.pre.max(), net.post.max())) == features["max_arc_weight"]
    weights = np.concatenate([net.pre[net.pre > 0], net.post[net.post > 0]])
    assert int(np.count_nonzero(weights > 1)) == features["arcs_with_weight_gt_1"]
    assert int(np.count_nonzero((net.pre > 0) & (net.post > 0))) == features["self_loop_pairs"]
    assert int(np.count_nonzero(net.pre.sum(axis=0) == 0)) == (
        features["transitions_without_input"])
    assert int(np.count_nonzero(net.post.sum(axis=0) == 0)) == (
        features["transitions_without_output"])
    assert document.n_pages == features["pages"]
    assert list(document.toolspecific) == sorted(features["toolspecific"])
    assert document.net_type == features["pnml_type"]
    assert net.name == model
    # Names equal ids in this set (README): the name label was read, not its graphics.
    assert net.place_names == net.place_ids
    assert net.transition_names == net.transition_ids


@pytest.mark.parametrize("model", MODELS)
def test_mcc_model_round_trips(model):
    net = read_pnml(MCC / model / "model.pnml")
    again = parse_pnml(write_pnml(net))
    assert again == net
    assert again.place_names == net.place_names
    assert again.transition_names == net.transition_names
    assert again.name == net.name


def test_largest_mcc_file_imports():
    # Its import time (target: under 0.5 s) is measured by benchmarks/bench_petrikit.py
    # --targets, not asserted here: a wall-clock bound is not a test.
    path = max((MCC / m / "model.pnml" for m in MODELS), key=lambda p: p.stat().st_size)
    net = read_pnml(path)
    assert net.n_places > 0 and net.n_transitions > 0


# -- the traps of the README, on small hand-written documents -----------------------
def test_arcs_before_nodes_names_after_graphics_comments_and_toolspecific():
    data = doc(
        "<!-- arcs first -->\n"
        '<arc id="a1" source="p" target="t"><inscription><graphics/><text> 2 </text>'
        "</inscription></arc>\n"
        '<arc id="a2" source="t" target="q"/>\n'
        '<toolspecific tool="nupn" version="1.1"><size places="2"/><structure units="1">'
        '<unit id="u0"><places>p q</places></unit></structure></toolspecific>\n'
        '<transition id="t"><name><graphics><offset x="0" y="0"/></graphics>'
        "<text>fire</text></name></transition>\n"
        '<place id="q"><name><text>Q</text></name></place>\n'
        '<place id="p"><initialMarking><text>\n  3\n</text></initialMarking>'
        '<toolspecific tool="Tina"><text>99</text></toolspecific></place>'
    )
    net = parse_pnml(data)
    assert net.place_ids == ("q", "p")
    assert net.place_names == ("Q", "p")
    assert net.transition_names == ("fire",)
    assert net.initial_marking.tolist() == [0, 3]
    assert net.pre.tolist() == [[0], [2]]
    assert net.post.tolist() == [[1], [0]]


def test_self_loop_is_kept_as_separate_pre_and_post_entries():
    net = parse_pnml(doc(
        '<place id="p"><initialMarking><text>1</text></initialMarking></place>'
        '<transition id="t"/>'
        '<arc id="a1" source="p" target="t"/><arc id="a2" source="t" target="p"/>'
    ))
    assert net.pre.tolist() == [[1]] and net.post.tolist() == [[1]]
    assert net.incidence.tolist() == [[0]]
    assert net.n_arcs == 2


def test_parallel_arcs_add_up():
    document = parse_pnml_document(doc(
        '<place id="p"/><transition id="t"/>'
        '<arc id="a1" source="p" target="t"/>'
        '<arc id="a2" source="p" target="t"><inscription><text>2</text></inscription></arc>'
    ))
    assert document.net.pre.tolist() == [[3]]
    assert document.n_arc_elements == 2


def test_iso_8859_1_declaration_is_honoured():
    text = (
        '<?xml version="1.0" encoding="ISO-8859-1"?>\n' + HEAD
        + '<place id="p"><name><text>caf\u00e9</text></name></place>' + TAIL
    )
    net = parse_pnml(text.encode("iso-8859-1"))
    assert net.place_names == ("caf\u00e9",)


def test_nested_pages_and_reference_nodes_resolve_to_their_targets():
    net = parse_pnml(doc(
        '<place id="p"><initialMarking><text>1</text></initialMarking></place>'
        '<page id="inner"><page id="deeper">'
        '<referencePlace id="rp1" ref="rp0"/>'
        '<referenceTransition id="rt" ref="t"/>'
        '<arc id="a1" source="rp1" target="rt"/>'
        '<arc id="a2" source="rt" target="q"/>'
        "</page>"
        '<transition id="t"/><place id="q"/>'
        '<referencePlace id="rp0" ref="p"/>'
        "</page>"
    ))
    document = parse_pnml_document(write_pnml(net))
    assert net.place_ids == ("p", "q")
    assert net.pre.tolist() == [[1], [0]]
    assert net.post.tolist() == [[0], [1]]
    assert document.net == net


def test_missing_inscription_means_one_and_missing_marking_means_zero():
    net = parse_pnml(doc('<place id="p"/><transition id="t"/><arc id="a" source="p" target="t"/>'))
    assert net.pre.tolist() == [[1]]
    assert net.initial_marking.tolist() == [0]


# -- errors: exact messages ----------------------------------------------------------
BAD_INPUTS = {
    "malformed": (
        doc('<place id="p">\n</plac>'),
        "f.pnml:4: malformed XML: mismatched tag (column 2)",
    ),
    "not a P/T net": (
        b'<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">\n'
        b'<net id="sn" type="http://www.pnml.org/version-2009/grammar/symmetricnet"/></pnml>',
        "f.pnml:2: element 'sn': net type "
        "'http://www.pnml.org/version-2009/grammar/symmetricnet' is not a Place/Transition "
        'net; expected type="http://www.pnml.org/version-2009/grammar/ptnet"',
    ),
    "missing target": (
        doc('<place id="p"/>\n<arc id="a7" source="p" target="t9"/>'),
        "f.pnml:4: element 'a7': arc target 't9' is not a place or transition of the net",
    ),
    "missing source": (
        doc('<transition id="t"/>\n<arc id="a8" source="ghost" target="t"/>'),
        "f.pnml:4: element 'a8': arc source 'ghost' is not a place or transition of the net",
    ),
    "negative weight": (
        doc('<place id="p"/><transition id="t"/>\n<arc id="a1" source="p" target="t">'
            "<inscription><text>-2</text></inscription></arc>"),
        "f.pnml:4: element 'a1': inscription (arc weight) '-2' is negative; "
        "it must be an integer >= 1",
    ),
    "zero weight": (
        doc('<place id="p"/><transition id="t"/>\n<arc id="a1" source="p" target="t">'
            "<inscription><text>0</text></inscription></arc>"),
        "f.pnml:4: element 'a1': inscription (arc weight) '0' is zero; "
        "it must be an integer >= 1",
    ),
    "fractional weight": (
        doc('<place id="p"/><transition id="t"/>\n<arc id="a1" source="p" target="t">'
            "<inscription><text>1.5</text></inscription></arc>"),
        "f.pnml:4: element 'a1': inscription (arc weight) '1.5' is not an integer; "
        "it must be an integer >= 1",
    ),
    "negative marking": (
        doc('\n<place id="p1"><initialMarking><text>-1</text></initialMarking></place>'),
        "f.pnml:4: element 'p1': initial marking '-1' is negative; it must be an integer >= 0",
    ),
    "non-integer marking": (
        doc('<place id="p1"><initialMarking><text>two</text></initialMarking></place>'),
        "f.pnml:3: element 'p1': initial marking 'two' is not an integer; "
        "it must be an integer >= 0",
    ),
    "duplicate id": (
        doc('<place id="p"/>\n<transition id="p"/>'),
        "f.pnml:4: element 'p': duplicate id 'p' (first used on line 3); "
        "ids must be unique in a PNML document",
    ),
    "arc between places": (
        doc('<place id="p"/><place id="q"/>\n<arc id="a1" source="p" target="q"/>'),
        "f.pnml:4: element 'a1': arc joins two places 'p' and 'q'; "
        "an arc must join a place and a transition",
    ),
    "arc between transitions": (
        doc('<transition id="t"/><transition id="u"/>\n<arc id="a1" source="t" target="u"/>'),
        "f.pnml:4: element 'a1': arc joins two transitions 't' and 'u'; "
        "an arc must join a place and a transition",
    ),
    "dangling reference": (
        doc('<transition id="t"/>\n<referencePlace id="rp" ref="t"/>'),
        "f.pnml:4: element 'rp': <referencePlace> refers to 't', which is not a place of "
        "the net",
    ),
    "reference cycle": (
        doc('<referencePlace id="r1" ref="r2"/>\n<referencePlace id="r2" ref="r1"/>'),
        "f.pnml:3: element 'r1': reference nodes form a cycle: r1 -> r2 -> r1",
    ),
    "inhibitor arc": (
        doc('<place id="p"/><transition id="t"/>\n<arc id="a1" source="p" target="t">'
            '<type value="inhibitor"/></arc>'),
        "f.pnml:4: element 'a1': arc type 'inhibitor' is not supported; "
        "only normal P/T arcs are",
    ),
    "huge marking": (
        doc('<place id="p1"><initialMarking><text>' + "9" * 5000 + "</text></initialMarking>"
            "</place>"),
        "f.pnml:3: element 'p1': initial marking '" + "9" * 5000 + "' exceeds the limit "
        "4611686018427387904",
    ),
    "no net": (b"<pnml/>", "f.pnml:1: the document holds no <net> element"),
    "wrong root": (b"<petrinet/>", "f.pnml:1: root element is <petrinet>, expected <pnml>"),
    "empty": (b"", "f.pnml:1: malformed XML: no element found (column 0)"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_gives_its_exact_message(case):
    data, message = BAD_INPUTS[case]
    with pytest.raises(PNMLError) as info:
        parse_pnml(data, "f.pnml")
    assert str(info.value) == message
    assert isinstance(info.value, ValueError)
    assert info.value.path == "f.pnml"


def test_error_carries_line_and_element_id():
    with pytest.raises(PNMLError) as info:
        parse_pnml(BAD_INPUTS["missing target"][0], "f.pnml")
    assert (info.value.line, info.value.element_id) == (4, "a7")


BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE pnml [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol9 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
]>
<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">
<place id="p"><name><text>&lol9;</text></name></place></page></net></pnml>
"""

XXE = b"""<?xml version="1.0"?>
<!DOCTYPE pnml [
<!ENTITY xxe SYSTEM "file:///etc/passwd">
]>
<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">
<place id="p"><name><text>&xxe;</text></name></place></page></net></pnml>
"""


def test_billion_laughs_is_refused_not_expanded():
    # Refused at the declaration, before any expansion (the time it takes is a benchmark
    # target of benchmarks/bench_petrikit.py --targets).
    with pytest.raises(PNMLError) as info:
        parse_pnml(BILLION_LAUGHS, "bomb.pnml")
    assert str(info.value) == (
        "bomb.pnml:3: XML entity declaration 'lol' refused: entity expansion and external "
        "entities are disabled (billion-laughs and XXE protection)"
    )


def test_external_entity_is_refused():
    with pytest.raises(PNMLError) as info:
        parse_pnml(XXE, "xxe.pnml")
    assert str(info.value) == (
        "xxe.pnml:3: XML external entity declaration 'xxe' refused: entity expansion and "
        "external entities are disabled (billion-laughs and XXE protection)"
    )
    assert "root:" not in str(info.value)


def test_undefined_entity_is_malformed_xml():
    with pytest.raises(PNMLError, match=r"malformed XML: undefined entity"):
        parse_pnml(b"<pnml>&passwd;</pnml>")


def test_missing_file_is_a_pnml_error(tmp_path):
    with pytest.raises(PNMLError, match=r"cannot read the file"):
        read_pnml(tmp_path / "absent.pnml")


# -- export -------------------------------------------------------------------------
def test_export_is_standard_pnml_with_inscriptions_only_when_not_one(tmp_path):
    net = (NetBuilder("demo").place("p", tokens=2).place("q")
           .transition("t", inputs={"p": 1}, outputs={"q": 3}).build())
    text = write_pnml(net).decode()
    assert 'xmlns="http://www.pnml.org/version-2009/grammar/pnml"' in text
    assert 'type="http://www.pnml.org/version-2009/grammar/ptnet"' in text
    assert text.count("<inscription>") == 1
    assert "<inscription><text>3</text></inscription>" in text
    assert text.count("<initialMarking>") == 1
    path = tmp_path / "demo.pnml"
    write_pnml_file(net, path)
    assert read_pnml(path) == net


def test_export_avoids_id_clashes_with_generated_page_and_arc_ids():
    net = (NetBuilder("page0").place("a1").place("page0_x")
           .transition("page0", inputs={"a1": 1}).transition("a2", outputs={"a1": 2}).build())
    assert parse_pnml(write_pnml(net)) == net


@given(nets(with_names=True))
def test_round_trip_on_random_nets(net):
    again = parse_pnml(write_pnml(net))
    assert again == net
    assert again.place_names == net.place_names
    assert again.transition_names == net.transition_names
    assert again.name == net.name


SEED = doc(
    '<place id="p"><name><text>p</text></name><initialMarking><text>2</text></initialMarking>'
    '</place>\n<transition id="t"/>\n<arc id="a" source="p" target="t"><inscription>'
    "<text>3</text></inscription></arc>"
)
SNIPPETS = [b"<", b">", b"&", b'"', b"</place>", b"<place id='p'/>", b"-1", b"0", b"1.5",
            b"x", b"<!ENTITY e 'v'>", b"&e;", b"]]>", b"\x00", b"\xff", b"<page>", b""]


@given(st.lists(st.tuples(st.integers(0, len(SEED)), st.integers(0, 6),
                          st.sampled_from(SNIPPETS)), min_size=1, max_size=3))
def test_mangled_documents_give_a_net_or_a_pnml_error_never_another_exception(edits):
    data = SEED
    for at, cut, snippet in edits:
        data = data[:at] + snippet + data[at + cut:]
    try:
        net = parse_pnml(data, "m.pnml")
    except PNMLError as err:
        assert str(err).startswith("m.pnml")
    else:
        assert (net.pre >= 0).all() and (net.initial_marking >= 0).all()


@given(nets(max_places=4, max_transitions=4))
def test_round_trip_is_a_fixed_point_of_the_text(net):
    text = write_pnml(net)
    assert write_pnml(parse_pnml(text)) == text
