"""TemporalCausalGraph: construction, validation, bad input."""

import pytest

from transcend_lab.core.symbols import Fault
from transcend_lab.model.tcg import TemporalCausalGraph


def test_faults_params_injections():
    t = TemporalCausalGraph()
    t.add_edge("f", "p", integrating=True, param="C", effect=-1)
    t.add_edge("p", "f", gain=-1, param="R", effect=-1)
    t.add_node("src")
    t.add_parameter("H", "src", 1)
    assert t.params() == ["C", "H", "R"]
    assert t.faults() == sorted(Fault.parse(s) for s in ["C+", "C-", "H+", "H-", "R+", "R-"])
    assert t.injections("C") == (("p", -1),)
    assert t.injections("H") == (("src", 1),)


@pytest.mark.parametrize("gain", [0, 2, 1.0, True, "+"])
def test_gain_not_pm1(gain):
    with pytest.raises(ValueError, match=r"edge 'a' -> 'b'.*gain"):
        TemporalCausalGraph().add_edge("a", "b", gain=gain)


def test_param_without_effect_names_edge():
    with pytest.raises(ValueError, match=r"edge 'a' -> 'b'.*'R'.*effect"):
        TemporalCausalGraph().add_edge("a", "b", param="R")
    with pytest.raises(ValueError, match="effect given without a parameter"):
        TemporalCausalGraph().add_edge("a", "b", effect=1)
    with pytest.raises(ValueError, match="effect"):
        TemporalCausalGraph().add_edge("a", "b", param="R", effect=0)


def test_algebraic_loop_names_cycle():
    t = TemporalCausalGraph()
    t.add_edge("a", "b")
    t.add_edge("b", "c", gain=-1)
    with pytest.raises(ValueError, match=r"algebraic loop a -> b -> c -> a"):
        t.add_edge("c", "a")
    t.add_edge("c", "a", integrating=True)  # a state loop is fine
    with pytest.raises(ValueError, match="algebraic loop"):
        TemporalCausalGraph.from_edges([("x", "y"), ("y", "x", -1)])


def test_unknown_node_and_measurement():
    t = TemporalCausalGraph.from_edges([("a", "b", 1, False, "R", 1)])
    with pytest.raises(ValueError, match="unknown node 'zz'"):
        t.add_measurement("M", "zz")
    with pytest.raises(ValueError, match="unknown measurement 'M'"):
        t.measured_node("M")
    with pytest.raises(ValueError, match="unknown parameter 'Q'"):
        t.injections("Q")
    with pytest.raises(ValueError, match="unknown node"):
        t.add_parameter("H", "nowhere", 1)


def test_with_measurements_and_copy():
    t = TemporalCausalGraph.from_edges([("a", "b"), ("b", "c", -1, True)], ["c"])
    u = t.with_measurements(["c", "a"])
    assert u.measurements == {"c": "c", "a": "a"} and t.measurements == {"c": "c"}


def test_unknown_sign_edge():
    """a -> b of unknown sign: forward propagation gives '.' at b (order 0), the backward
    search from b does not cross it, so no hypothesis about the fault R at a."""
    from transcend_lab.diagnosis.hypotheses import backward_labels
    from transcend_lab.diagnosis.signatures import propagate
    t = TemporalCausalGraph.from_edges([("x", "a", 1, False, "R", 1), ("a", "b", 1)], ["b"])
    t.mark_unknown_sign("a", "b")
    assert propagate(t, "R+", order=1)["b"] == [2, 0]
    assert set(backward_labels(t, "b", "+")) == {"b"}
    with pytest.raises(ValueError, match="not in the graph"):
        t.mark_unknown_sign("b", "a")


def test_caches_follow_edits_of_the_public_graph():
    """``tcg.graph`` is a plain networkx graph: editing it in place (flip a gain, add an
    edge or a parameter) must change what the cached queries return."""
    from transcend_lab.diagnosis.signatures import predict_signatures

    t = TemporalCausalGraph.from_edges([("a", "b", 1, False, "R", 1), ("b", "c", 1, True)],
                                       ["b", "c"])
    assert str(predict_signatures(t, "R+", order=1)["c"]) == "0+"
    t.graph.edges["b", "c"]["gain"] = -1
    assert str(predict_signatures(t, "R+", order=1)["c"]) == "0-"
    t.graph.add_edge("a", "c", gain=1, integrating=False, param="K", effect=1)
    assert "K" in t.params() and t.injections("K") == (("c", 1),)
    assert t.instantaneous_order().index("a") < t.instantaneous_order().index("c")
    t.mark_unknown_sign("b", "c")
    assert str(predict_signatures(t, "R+", order=1)["c"]) == "0."


def test_an_unresolved_parameter_propagates_unknown_and_is_generated_both_ways():
    from transcend_lab.core.symbols import UNKNOWN_CODE
    from transcend_lab.diagnosis.hypotheses import generate_hypotheses
    from transcend_lab.diagnosis.signatures import propagate

    t = TemporalCausalGraph.from_edges([("e", "f", 1, True, "I", -1),
                                        ("f", "p", 1, False, "R", 1)], ["p"])
    assert sorted(map(str, generate_hypotheses(t, "p", "+"))) == ["I-", "R+"]
    t.mark_unresolved(["I"])
    assert propagate(t, "I+", order=1)["p"][0] == UNKNOWN_CODE
    assert propagate(t, "R+", order=1)["p"] == [1, 0]  # other faults keep their signs
    assert sorted(map(str, generate_hypotheses(t, "p", "+"))) == ["I+", "I-", "R+"]
    assert t.copy().unresolved_params() == ("I",)
    with pytest.raises(ValueError, match="not parameters"):
        t.mark_unresolved(["nope"])
