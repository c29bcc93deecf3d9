"""Bond graph -> TCG: the two-tank system against a hand-written TCG; causality errors."""

import pytest

from transcend_lab.diagnosis.signatures import predict_signatures
from transcend_lab.model.bondgraph import BondGraph
from transcend_lab.model.tcg import TemporalCausalGraph


def two_tank_bg(fast=()):
    bg = BondGraph()
    bg.add_element("Sf", "Fin")
    bg.add_junction("0", "J1", "p1")
    bg.add_element("C", "C1", "C1")
    bg.add_junction("1", "J12", "f12")
    bg.add_element("R", "R1", "R1")
    bg.add_junction("0", "J2", "p2")
    bg.add_element("C", "C2", "C2")
    bg.add_element("R", "R2", "R2")
    for a, b in [("Fin", "J1"), ("J1", "C1"), ("J1", "J12"), ("J12", "R1"), ("J12", "J2"),
                 ("J2", "C2"), ("J2", "R2")]:
        bg.add_bond(a, b)
    bg.add_sensor("p1", "p1")
    bg.add_sensor("p2", "p2")
    return bg


def test_two_tanks_equals_hand_tcg():
    """By hand (sigma = +1 into the junction):
    J1: C1 imposes p1, so C1's bond is the strong one: f_C1 = f_Fin - f12.
    J12: p1 and p2 come from the 0-junctions, R1 receives the effort:
    e_R1 = p1 - p2, f12 = e_R1 / R1 (R1+ lowers f12: effect -1).
    J2: f_C2 = f12 - f_R2; R2 receives p2: f_R2 = p2 / R2.
    C: f_C -> p integrating, C+ lowers p (effect -1)."""
    hand = TemporalCausalGraph.from_edges([
        ("f_Fin", "f_C1", 1), ("f12", "f_C1", -1), ("f_C1", "p1", 1, True, "C1", -1),
        ("p1", "e_R1", 1), ("p2", "e_R1", -1), ("e_R1", "f12", 1, False, "R1", -1),
        ("f12", "f_C2", 1), ("f_R2", "f_C2", -1), ("f_C2", "p2", 1, True, "C2", -1),
        ("p2", "f_R2", 1, False, "R2", -1)], ["p1", "p2"])
    got = two_tank_bg().to_tcg()
    assert got.edge_list() == hand.edge_list()
    assert got.measurements == hand.measurements
    s = predict_signatures(got, "R2+", 3)
    assert (str(s["p1"]), str(s["p2"])) == ("00+-", "0+-+")


def test_fast_storage_and_algebraic_loop_resolution():
    """C2 fast: J2 has no storage, so p2 = R2 f_R2 with f_R2 = f12, and f12 = (p1 - p2)/R1:
    the loop f12 -> p2 -> e_R1 -> f12 has gain (+)(-)(+) < 0.  Solved:
    p2 = R2 p1 / (R1 + R2), f12 = p1 / (R1 + R2): p1 raises both; R2+ raises p2 at once
    and lowers f12 at once, so p1 rises at order 1: p1 '0+', p2 '++' (p1's rise feeds p2).
    R1+ lowers f12 and p2 at once: p1 '0+', p2 '-+'."""
    t = two_tank_bg(fast=("C2",)).to_tcg(fast=("C2",))
    t.check()
    s = predict_signatures(t, "R2+", 1)
    assert (str(s["p1"]), str(s["p2"])) == ("0+", "++")
    s = predict_signatures(t, "R1+", 1)
    assert (str(s["p1"]), str(s["p2"])) == ("0+", "-+")
    assert "C2" not in t.params()


def test_causal_conflict():
    """Two capacitors on one 0-junction: the second is forced into derivative causality."""
    bg = BondGraph()
    bg.add_junction("0", "J", "p")
    bg.add_element("C", "Ca")
    bg.add_element("C", "Cb")
    bg.add_bond("J", "Ca")
    bg.add_bond("J", "Cb")
    with pytest.raises(ValueError, match="Cb.*derivative causality|causal conflict"):
        bg.to_tcg()
    bg2 = BondGraph()
    bg2.add_element("Se", "S1")
    bg2.add_element("Se", "S2")
    bg2.add_junction("0", "J")
    bg2.add_bond("S1", "J")
    bg2.add_bond("S2", "J")
    with pytest.raises(ValueError, match="causal conflict at 0-junction 'J'"):
        bg2.to_tcg()


def test_bad_input():
    bg = BondGraph()
    with pytest.raises(ValueError, match="kind"):
        bg.add_element("X", "a")
    bg.add_element("R", "R")
    bg.add_junction("1", "J")
    with pytest.raises(ValueError, match="bonds point into R"):
        bg.add_bond("R", "J")
    with pytest.raises(ValueError, match="unknown element 'nope'"):
        bg.add_bond("J", "nope")
    with pytest.raises(ValueError, match="fast"):
        bg.to_tcg(fast=("R",))
    with pytest.raises(ValueError, match="needs 1 bond"):
        bg.to_tcg()


def test_tf_and_positive_loop():
    """Se -> 1 -> TF(n) -> 0 with C: e_C = p, TF: p1 = n p (e1 = n e2), f2 = n f1."""
    bg = BondGraph()
    bg.add_element("Se", "E")
    bg.add_junction("1", "J1", "f1")
    bg.add_element("I", "L", "L")
    bg.add_element("TF", "T", "n")
    bg.add_junction("0", "J0", "p")
    bg.add_element("C", "C")
    for a, b in [("E", "J1"), ("J1", "L"), ("J1", "T"), ("T", "J0"), ("J0", "C")]:
        bg.add_bond(a, b)
    t = bg.to_tcg()
    el = t.edge_list()
    assert ("p", "e_b2", 1, False, "n", 1) in el  # e1 = n e2
    assert ("f1", "f_b3", 1, False, "n", 1) in el  # f2 = n f1


def test_aggregate_of_two_volumes_with_advection_loop():
    """Two well-mixed volumes a, b on a loop: advection sources q_ab (into b, rho cp Q
    (T_a - T_b)) and q_ba (into a, rho cp Q (T_b - T_a)) modulated by both temperatures;
    heater Sf q_in into a, loss R G_out from b.  By hand: d(C_a T_a + C_b T_b)/dt =
    q_in + q_ab + q_ba - f_Gout = q_in - f_Gout (q_ab + q_ba = 0).  Declared internal, the
    advection does not enter the aggregate H; not declared, both advection sources do
    (+1 each: what a graph that cannot see the cancellation produces)."""
    def build(internal):
        bg = BondGraph()
        for j in ("a", "b"):
            bg.add_junction("0", f"0_{j}", label=f"T_{j}")
            bg.add_element("C", f"C{j}")
            bg.add_bond(f"0_{j}", f"C{j}")
        bg.add_element("Sf", "q_in")
        bg.add_element("Sf", "q_ab")
        bg.add_element("Sf", "q_ba")
        bg.add_element("R", "Gout", conductance=True)
        bg.add_bond("q_in", "0_a")
        bg.add_bond("q_ba", "0_a")
        bg.add_bond("q_ab", "0_b")
        bg.add_bond("0_b", "Gout")
        for src, up, down in (("q_ab", "T_a", "T_b"), ("q_ba", "T_b", "T_a")):
            bg.add_modulation(up, src, +1)
            bg.add_modulation(down, src, -1)
        bg.add_aggregate("H", ("Ca", "Cb"), internal=internal)
        return bg.to_tcg().graph
    g = build(("q_ab", "q_ba"))
    assert {u: g.edges[u, "H"]["gain"] for u in g.predecessors("H")} == \
        {"f_q_in": 1, "f_Gout": -1}
    assert all(g.edges[u, "H"]["integrating"] for u in g.predecessors("H"))
    g = build(())
    assert {u: g.edges[u, "H"]["gain"] for u in g.predecessors("H")} == \
        {"f_q_in": 1, "f_Gout": -1, "f_q_ab": 1, "f_q_ba": 1}


def test_aggregate_bad_input():
    bg = BondGraph()
    bg.add_junction("0", "0_a", label="T")
    bg.add_element("C", "Ca")
    bg.add_element("C", "Cb")
    bg.add_element("R", "G", conductance=True)
    bg.add_element("Sf", "q")
    with pytest.raises(ValueError, match="storages"):
        bg.add_aggregate("H", ("Ca", "G"))
    with pytest.raises(ValueError, match="storages"):
        bg.add_aggregate("H", ("Ca",))
    with pytest.raises(ValueError, match="storages"):
        bg.add_aggregate("H", ("Ca", "Ca"))
    with pytest.raises(ValueError, match="internal"):
        bg.add_aggregate("H", ("Ca", "Cb"), internal=("G",))
