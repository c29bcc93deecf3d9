"""Backward propagation: hand-derived sets and the backward/forward invariant."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_signatures import feedback_loop, one_tank, two_tanks

from transcend_lab.diagnosis.hypotheses import backward_labels, generate_hypotheses
from transcend_lab.diagnosis.signatures import predict_signatures
from transcend_lab.model.tcg import TemporalCausalGraph


def names(fs):
    return sorted(map(str, fs))


def test_one_tank():
    """p high: either the outflow resistance rose (less outflow) or C fell (p = V/C)."""
    assert names(generate_hypotheses(one_tank(), "p", "+")) == ["C-", "R+"]
    assert names(generate_hypotheses(one_tank(), "p", "-")) == ["C+", "R-"]
    # f_out high: R- (order 0) or C- (p jumps up, f_out = p/R follows)
    assert names(generate_hypotheses(one_tank(), "f_out", "+")) == ["C-", "R-"]


def test_two_tanks():
    """p1 high: C1- (jump), R1+ (less flow to tank 2), and through p2 -> f12: p2 high
    (C2- or R2+) -> f12 low -> p1 rises."""
    t = two_tanks()
    assert names(generate_hypotheses(t, "p1", "+")) == ["C1-", "C2-", "R1+", "R2+"]
    # C2-: p2 jumps up (order 0), f12 drops at once, p1 rises at order 1: one dt edge;
    # R2+ needs two (f_out -> p2 and f12 -> p1)
    assert names(generate_hypotheses(t, "p1", "+", max_integrations=1)) == ["C1-", "C2-", "R1+"]
    assert names(generate_hypotheses(t, "p1", "+", max_integrations=0)) == ["C1-"]
    assert names(generate_hypotheses(t, "p2", "-")) == ["C1+", "C2+", "R1+", "R2-"]


def test_feedback_loop():
    assert names(generate_hypotheses(feedback_loop(), "p", "+")) == ["C-", "Kv+"]
    assert names(generate_hypotheses(feedback_loop(), "p", "-")) == ["C+", "Kv-"]


def test_normal_measurement_does_not_stop_and_conflict_stops():
    """a -> m1 -> m2 with m1 measured: the search from m2 continues through m1.
    In a -(+)-> b, a -(-)-> c -(+)-> b the second path meets a (already labelled)."""
    t = TemporalCausalGraph.from_edges([("a", "m1", 1, False, "P", 1), ("m1", "m2", 1, True)],
                                       ["m1", "m2"])
    assert names(generate_hypotheses(t, "m2", "+")) == ["P+"]
    t = TemporalCausalGraph.from_edges([("q", "a", 1, False, "P", 1), ("a", "b", 1),
                                        ("a", "c", -1), ("c", "b", 1)], ["b"])
    lab = backward_labels(t, "b", "+")
    assert lab["a"] == (1, 0) and lab["c"] == (1, 0)
    assert names(generate_hypotheses(t, "b", "+")) == ["P+"]


def test_bad_input():
    with pytest.raises(ValueError, match="deviation"):
        generate_hypotheses(one_tank(), "p", "0")
    with pytest.raises(ValueError, match="deviation"):
        generate_hypotheses(one_tank(), "p", "x")
    with pytest.raises(ValueError, match="deviation"):
        generate_hypotheses(one_tank(), "p", None)
    with pytest.raises(ValueError, match="unknown measurement 'q'"):
        generate_hypotheses(one_tank(), "q", "+")
    with pytest.raises(ValueError, match="max_integrations"):
        generate_hypotheses(one_tank(), "p", "+", max_integrations=-1)


def random_conflict_free(seed: int, n: int = 12):
    """Random TCG without conflicting paths: every node gets a potential pi(v) = +-1 and
    every edge the gain pi(u) pi(v), so all paths u ~> v have the same sign.
    Instantaneous edges only go forward in a random order (no algebraic loops);
    integrating edges go anywhere.  Each parameter labels one edge."""
    rng = np.random.default_rng(seed)
    order = rng.permutation(n)
    pi = rng.choice([-1, 1], n)
    edges, k = {}, 0
    for _ in range(int(rng.integers(n, 3 * n))):
        a, b = rng.choice(n, 2, replace=False)
        integ = bool(rng.random() < 0.4)
        if not integ and order[a] > order[b]:
            a, b = b, a
        if (f"v{a}", f"v{b}") in edges or (f"v{b}", f"v{a}") in edges:
            continue
        p = None
        if rng.random() < 0.5:
            p, k = f"P{k}", k + 1
        edges[(f"v{a}", f"v{b}")] = (int(pi[a] * pi[b]), integ, p,
                                     None if p is None else int(rng.choice([-1, 1])))
    meas = [f"v{i}" for i in rng.choice(n, 3, replace=False)]
    t = TemporalCausalGraph.from_edges([(u, v, *d) for (u, v), d in edges.items()])
    for i in range(n):
        t.add_node(f"v{i}")
    for m in meas:
        t.add_measurement(m)
    return t


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from(["+", "-"]), st.sampled_from([None, 0, 1, 2]))
def test_backward_forward_invariant(seed, s, limit):
    """generate_hypotheses(m, s) = {f : first non-zero symbol of f's signature at m is s}
    (restricted to first effects at order <= limit when a limit is given)."""
    t = random_conflict_free(seed)
    if not t.params():
        return
    k = t.graph.number_of_nodes() + 1
    for m in t.measurements:
        want = set()
        for f in t.faults():
            fn = predict_signatures(t, f, k)[m].first_nonzero()
            if fn is not None and fn[1].value == s and (limit is None or fn[0] <= limit):
                want.add(f)
        assert "." not in "".join(str(predict_signatures(t, f, k)[m]) for f in t.faults())
        assert generate_hypotheses(t, m, s, max_integrations=limit) == want
