import numpy as np
import pytest

from petrikit import FiringError, NetBuilder, NetDefinitionError
from petrikit.models import CARRY_MODELS, carry_feedback, carry_printed


def test_builder_weights_and_semantics():
    net = (
        NetBuilder("w").place("a", tokens=3).place("b")
        .transition("t", inputs={"a": 2}, outputs={"b": 5}).build()
    )
    assert net.pre.tolist() == [[2], [0]]
    assert net.incidence.tolist() == [[-2], [5]]
    m1 = net.fire(net.initial_marking, "t")
    assert m1.tolist() == [1, 5]
    assert not net.is_enabled(m1, "t")
    with pytest.raises(FiringError, match="'t' is not enabled"):
        net.fire(m1, "t")


def test_net_is_immutable_and_hashes_by_value():
    a, b = carry_printed(), carry_printed()
    assert a == b and hash(a) == hash(b)
    with pytest.raises(ValueError):
        a.pre[0, 0] = 7
    assert a != carry_feedback()


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda b: b.place("p").place("p"), "duplicate id 'p'"),
        (lambda b: b.place("p", tokens=-1), "must be an integer >= 0"),
        (lambda b: b.place("p").transition("t").arc("p", "t", 0), "positive integer"),
        (lambda b: b.place("p").transition("t").arc("p", "x").build(), "unknown node 'x'"),
        (lambda b: b.place("p").place("q").arc("p", "q").build(), "join a place and a transition"),
    ],
)
def test_builder_rejects_bad_definitions(build, message):
    with pytest.raises(NetDefinitionError, match=message):
        build(NetBuilder())


def test_carry_printed_matches_spec_arcs():
    net = carry_printed()
    assert net.preset("t1") == ("P1", "P3") and net.postset("t1") == ("P4",)
    assert net.preset("t3") == ("P2", "P5") or set(net.preset("t3")) == {"P2", "P5"}
    assert set(net.postset("t4")) == {"P7", "P8"}
    final = net.fire_sequence(["t1", "t2", "t3", "t4", "t5", "t6", "t7"])
    assert net.format_marking(final) == "{P2: 1, P3: 1}"
    assert not net.enabled(final).any()


def test_all_carry_models_build():
    for name, make in CARRY_MODELS.items():
        net = make()
        assert net.name == name
        assert np.all(net.initial_marking >= 0)
