"""Benchmark: hypothesis generation and signature prediction on synthetic TCGs.

Random TCGs with 1e2, 1e3 and 1e4 nodes, about 3 edges per node (30 % integrating,
instantaneous edges forward in a random order so there is no algebraic loop), a
parameter on 20 % of the edges and 4 measurements.  Per size: the time of
``generate_hypotheses`` for every measurement and both signs, and of
``predict_signatures`` per fault (a fixed sample of faults; order k = 3).  The growth
exponent is the log-log slope of the time per operation against edges x (k + 1);
the goal is close to 1 (linear).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from transcend_lab.diagnosis.hypotheses import generate_hypotheses
from transcend_lab.diagnosis.signatures import predict_signatures
from transcend_lab.model.tcg import TemporalCausalGraph


def synthetic_tcg(n: int, seed: int = 0, degree: float = 3.0) -> TemporalCausalGraph:
    """Random TCG of ``n`` nodes (see module docstring)."""
    rng = np.random.default_rng(seed)
    rank = rng.permutation(n)
    m = int(degree * n)
    a = rng.integers(0, n, m)
    b = rng.integers(0, n, m)
    integ = rng.random(m) < 0.3
    gains = rng.choice([-1, 1], m)
    has_p = rng.random(m) < 0.2
    effects = rng.choice([-1, 1], m)
    edges, seen, k = [], set(), 0
    for i in range(m):
        u, v = int(a[i]), int(b[i])
        if u == v:
            continue
        if not integ[i] and rank[u] > rank[v]:
            u, v = v, u
        if (u, v) in seen:
            continue
        seen.add((u, v))
        p = None
        if has_p[i]:
            p, k = f"P{k}", k + 1
        edges.append((f"v{u}", f"v{v}", int(gains[i]), bool(integ[i]), p,
                      int(effects[i]) if p else None))
    t = TemporalCausalGraph.from_edges(edges)
    for i in rng.choice(n, 4, replace=False):
        if f"v{i}" not in t.graph:
            t.add_node(f"v{i}")
        t.add_measurement(f"v{i}")
    return t


def _time(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run(quick: bool, out_dir: Path) -> dict:
    order = 3
    sizes = [100, 1000, 10000]
    n_faults = 10 if quick else 30
    repeats = 2 if quick else 5
    rows = []
    for n in sizes:
        t = synthetic_tcg(n, seed=1)
        e = t.graph.number_of_edges()
        faults = t.faults()[:: max(1, len(t.faults()) // n_faults)][:n_faults]

        def hyp(t: TemporalCausalGraph = t) -> None:
            for m in t.measurements:
                for s in "+-":
                    generate_hypotheses(t, m, s)

        def sig(t: TemporalCausalGraph = t, faults: list = faults) -> None:
            for f in faults:
                predict_signatures(t, f, order)

        th = _time(hyp, repeats) / (2 * len(t.measurements))
        ts = _time(sig, repeats) / len(faults)
        rows.append({"nodes": t.graph.number_of_nodes(), "edges": e, "faults": len(t.faults()),
                     "hypotheses_s": th, "signature_per_fault_s": ts})
    x = np.log([r["edges"] * (order + 1) for r in rows])
    slope_h = float(np.polyfit(x, np.log([r["hypotheses_s"] for r in rows]), 1)[0])
    slope_s = float(np.polyfit(x, np.log([r["signature_per_fault_s"] for r in rows]), 1)[0])
    summary = [
        {"benchmark": "diagnosis", "metric": "growth exponent, generate_hypotheses",
         "value": slope_h, "target": "<= 1.2", "met": slope_h <= 1.2},
        {"benchmark": "diagnosis", "metric": "growth exponent, predict_signatures per fault",
         "value": slope_s, "target": "<= 1.2", "met": slope_s <= 1.2},
    ]
    for r in rows:
        summary.append({"benchmark": "diagnosis",
                        "metric": f"hypotheses + one signature, {r['nodes']} nodes (s)",
                        "value": r["hypotheses_s"] + r["signature_per_fault_s"],
                        "target": None, "met": None})
    return {"order": order, "sizes": rows, "exponent_hypotheses": slope_h,
            "exponent_signatures": slope_s, "summary": summary}
