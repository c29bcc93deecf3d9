"""Smoke tests of bench/: every module imports, the calibration helpers are right on tiny
cases derived by hand or from closed forms, and the peer adapters match independent
brute force.  Peers are optional (the ``bench`` extra): those tests skip cleanly."""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
from scipy.stats import norm

from bench import common


@pytest.mark.parametrize("name", ["common", "peers", "bench_detection", "bench_throughput",
                                  "bench_estimation", "bench_symbols", "bench_skab",
                                  "bench_identification"])
def test_module_imports_and_follows_protocol(name):
    mod = importlib.import_module(f"bench.{name}")
    if name.startswith("bench_"):
        assert callable(mod.run)
        assert isinstance(mod.NAME, str)


def test_records_by_hand():
    r = common.records(np.array([1.0, 0.5, 2.0, 2.0, 3.0, -1.0]))
    assert r.index.tolist() == [0, 2, 4]
    assert r.value.tolist() == [1.0, 2.0, 3.0]
    assert r.length == 6
    assert common.first_passage(r, 1.5) == 2
    assert common.first_passage(r, 3.0) == 4
    assert common.first_passage(r, 3.5) is None


def test_records_skip_leading_minus_inf():
    r = common.records(np.array([-np.inf, -np.inf, 0.2, 0.1, 0.4]))
    assert common.first_passage(r, 0.0) == 2
    assert common.first_passage(r, 0.3) == 4


def test_arl_from_passages_by_hand():
    # runs of 100: alarms after 10 and 20 samples, one censored: (10 + 100 + 20) / 2
    assert common.arl_from_passages([9, None, 19], [100, 100, 100]) == 65.0
    assert common.arl_from_passages([None, None], [5, 5]) == math.inf


def test_arl_at_matches_direct_scan():
    rng = np.random.default_rng(3)
    stats = [rng.standard_normal(50).cumsum() for _ in range(20)]
    recs = [common.records(s) for s in stats]
    h = 4.0
    direct = []
    for s in stats:
        hit = np.flatnonzero(s >= h)
        direct.append(int(hit[0]) if hit.size else None)
    arl, n = common.arl_at(recs, h)
    assert n == sum(d is not None for d in direct)
    assert arl == pytest.approx(common.arl_from_passages(direct, [50] * 20))


def test_calibrate_threshold_on_memoryless_statistic():
    # statistic |Z_k| iid: run length is geometric with p = 2 (1 - Phi(h)), so the
    # threshold for ARL0 = gamma is Phi^-1(1 - 1 / (2 gamma)) exactly.
    gamma = 50.0
    rng = np.random.default_rng(0)
    recs = [common.records(np.abs(rng.standard_normal(200))) for _ in range(300)]
    h = common.calibrate_threshold(recs, gamma)
    assert h == pytest.approx(norm.ppf(1 - 1 / (2 * gamma)), abs=0.08)
    assert common.arl_at(recs, h)[0] == pytest.approx(gamma, rel=0.02)


def test_calibrate_threshold_rejects_impossible_target():
    recs = [common.records(np.abs(np.random.default_rng(1).standard_normal(20)))]
    with pytest.raises(ValueError, match="arl0"):
        common.calibrate_threshold(recs, 1e6)


def test_bisect_monotone():
    assert common.bisect_monotone(lambda p: p * p, 0.0, 2.0, 2.0, iters=40) == pytest.approx(
        math.sqrt(2), abs=1e-9)
    assert common.bisect_monotone(lambda p: -p, -2.0, 0.0, 1.0, iters=40,
                                  increasing=False) == pytest.approx(-1.0, abs=1e-9)


def test_row_cleans_non_finite():
    r = common.row("b", "m", float("nan"), ">= 1", False)
    assert r == {"benchmark": "b", "metric": "m", "value": None, "target": ">= 1",
                 "met": False}


def _brute_glr(x):
    c = np.concatenate([[0.0], np.cumsum(x)])
    out = np.empty(x.size)
    for k in range(1, x.size + 1):
        j = np.arange(k)
        out[k - 1] = np.max((c[k] - c[j]) ** 2 / (2.0 * (k - j)))
    return out


def test_focus_adapter_equals_brute_force_glr():
    pytest.importorskip("changepoint_online")
    from bench import peers

    x = np.random.default_rng(5).standard_normal(300)
    x[150:] += 0.8
    np.testing.assert_allclose(peers.focus_statistic(x, 0.0, 1.0), _brute_glr(x),
                               rtol=1e-10, atol=1e-10)
    # mu0 and sigma: the statistic is that of (x - mu0) / sigma
    np.testing.assert_allclose(peers.focus_statistic(3.0 + 2.0 * x, 3.0, 2.0), _brute_glr(x),
                               rtol=1e-10, atol=1e-10)


def test_pagehinkley_replica_equals_river():
    pytest.importorskip("river")
    from bench import peers

    x = np.random.default_rng(6).standard_normal(600)
    assert peers.pagehinkley_replica_error(x, 0.25, alpha=1.0) < 1e-9
    assert peers.pagehinkley_replica_error(x, 0.25, alpha=1 - 1e-3) < 1e-9


def test_detecta_statistic_by_hand():
    pytest.importorskip("detecta")
    from bench import peers

    # g+: 0, 0.5, 2.0, 0.5 ; g-: 0, 0, 0, 0.5   (drift 0.5, reference 0, x[0] ignored)
    g = peers.detecta_statistic(np.array([0.0, 1.0, 2.0, -1.0]), 0.0, 0.5)
    np.testing.assert_allclose(g, [0.0, 0.5, 2.0, 0.5])
    assert peers.detecta_first_alarm(np.array([0.0, 1.0, 2.0, -1.0]), 0.0, 0.5, 1.0) == 2


def test_pelt_adapter_finds_a_large_step():
    pytest.importorskip("ruptures")
    from bench import peers

    x = np.random.default_rng(7).standard_normal(120) * 0.1
    x[70:] += 5.0
    assert peers.pelt_onset(x, 0.1, 60) == 70


def test_adwin_adapter_flags_a_large_step():
    pytest.importorskip("river")
    from bench import peers

    x = np.random.default_rng(8).standard_normal(2000) * 0.1
    x[1000:] += 3.0
    a = peers.adwin_first_alarm(x, 0.002)
    assert a is not None and 1000 <= a < 1100


# --- the independent plant of the cross-check benchmark (bench/independent_plant.py) ----


def test_crosscheck_module_follows_protocol():
    test_module_imports_and_follows_protocol("bench_crosscheck")
    from bench import bench_crosscheck

    jobs = bench_crosscheck.recording_set(quick=False)
    assert len(jobs) == 40
    assert len(bench_crosscheck.recording_set(quick=True)) < 10


def test_independent_plant_imports_nothing_of_the_package():
    import ast
    from pathlib import Path

    from bench import independent_plant

    tree = ast.parse(Path(independent_plant.__file__).read_text())
    imported = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    imported += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in imported if m.startswith(("transcend_lab", "bench"))]


def test_independent_plant_nominal_steady_state_is_sensible():
    from bench import independent_plant as ip

    v = ip.validate_steady_state()
    n = v["numbers"]
    assert v["ok"], {k: c for k, c in v["checks"].items() if not c["ok"]}
    # docs/cooling_model.md section 6, with this implementation's own inventory
    assert n["T1"] == pytest.approx(88.90, abs=0.5)
    assert n["T2"] == pytest.approx(89.06, abs=0.5)
    assert n["T_m"] > n["T2"] > n["T1"] > n["T_r"]          # heat flows metal -> radiator
    assert n["Q_Lps"] == pytest.approx(0.530, abs=0.02)
    assert n["x"] == pytest.approx(0.255, abs=0.02)
    assert n["P2"] - n["P1"] == pytest.approx(0.99, abs=0.2)
    assert 170.0 < n["P1"] < 190.0 and n["P_top_kPa"] < n["P1"]
    assert abs(n["heat_balance_W"]) < 1.0
    assert n["Q_jacket_W"] == pytest.approx(n["Q_rad_W"] + n["Q_housing_W"], rel=1e-6)
    assert n["max_abs_rhs"] < 1e-6


def test_independent_upper_leak_loop_is_solved():
    """The P1 / upper-hose hole loop of docs/cooling_model.md section 2.2 (brentq)."""
    from bench import independent_plant as ip

    p = ip.PlantCoefficients()
    dh = -p.rho * ip.G * p.z_P1
    area = p.Cd * math.pi * 3e-3 ** 2 / 4
    for Qe in (0.53e-3, 0.0, -0.2e-3):
        P1, f = ip._solve_p1(75e3, Qe, p.k_uh, area, dh, p.rho)
        q = Qe - f
        assert abs(P1 - 75e3 - p.k_uh * q * abs(q)) < 1e-6
        assert f == pytest.approx(ip._orifice(area, P1 + dh, p.rho))
    # a hole bigger than the pump's delivery reverses the upper hose's flow
    P1, f = ip._solve_p1(75e3, 0.53e-3, p.k_uh, 20 * area, dh, p.rho)
    assert 0.53e-3 - f < 0 and P1 < 75e3
    assert ip._solve_p1(75e3, 0.53e-3, p.k_uh, 0.0, dh, p.rho) == (
        75e3 + p.k_uh * 0.53e-3 ** 2, 0.0)


@pytest.mark.parametrize("scenario", ["upper_hose_leak", "air_charge_loss"])
def test_independent_extended_faults_first_deviations(scenario):
    """docs/cooling_model.md section 8: both drop P1 and P2 at once; the upper-hose leak
    cools T1 and T2 after about 6 s, the air-charge loss leaves them."""
    from bench import independent_plant as ip

    frame, meta = ip.simulate(scenario, seed=0, duration=25.0, noise_scale=0.0, spread=0.0)
    fd = meta["first_deviations"]
    assert fd["P1"][0] == fd["P2"][0] == "-" and fd["P1"][1] <= 0.04
    want_t = "-" if scenario == "upper_hose_leak" else "0"
    assert fd["T1"][0] == fd["T2"][0] == want_t
    drop = frame["P1"].iloc[-1] - frame["P1"].iloc[int(14.9 / 0.02)]
    # 3 mm hole: about 50 kPa in 10 s; a fifth of the air: -0.2 P_top less the hose's 1 kPa
    assert (-60 < drop < -40) if scenario == "upper_hose_leak" else (-36 < drop < -34)


def _independent_recording(tmp_path, scenario, duration):
    from bench import independent_plant as ip

    frame, meta = ip.simulate(scenario, seed=0, sample_time=0.02, duration=duration)
    path = ip.write_recording(tmp_path / f"{scenario}_s0", frame, meta)
    assert path.read_text().splitlines()[0] == "time,T1,T2,P1,P2"
    assert sorted(path.parent.glob(f"{scenario}_s0.*")) == [path, path.with_suffix(".json")]
    return path, meta


def test_independent_large_leak_diagnosed_from_csv(tmp_path):
    from transcend_lab.pipeline import diagnose_recording

    path, meta = _independent_recording(tmp_path, "large_leak", 30.0)
    assert meta["fault"]["name"] == "Rleak-" and meta["fault"]["size"] == 8.0
    run = diagnose_recording(path)
    assert run.recording.meta["fault"]["time"] == 15.0         # the sidecar was read
    out = run.to_json()
    assert 15.0 <= out["detected_at"] <= 15.5
    assert "Rleak-" in out["candidates"]
    best = out["identification"][0]
    assert best["fault"] == "Rleak-" and not best["rejected"]
    assert best["size_estimate"] == pytest.approx(8.0, rel=0.10)


def test_independent_nominal_run_gives_no_alarm(tmp_path):
    from transcend_lab.pipeline import diagnose_recording

    path, meta = _independent_recording(tmp_path, "nominal", 60.0)
    assert meta["fault"] is None
    out = diagnose_recording(path).to_json()
    assert out["detected_at"] is None and out["candidates"] == []


def test_independent_small_leak_is_ranked_first_with_the_onset_profiled(tmp_path):
    """Seed 0 of the independent plant's small leak (1.5 mm from 15 s): the starting scan's
    2 mm leak fits best at the end of the onset range, and a size search held near that
    onset walked back 0.4 s per pass, so the start of ``Rleak-`` left chi2 6829 (about 350
    at the true onset), its fit ended in the ramp-onset valley at 362.6 and the top-tank
    leak (346.1) ranked first.  With each trial's onset searched over the whole (2 s) range
    the start is 354 and ``Rleak-`` fits better than ``Rleak_rad-``."""
    from transcend_lab.pipeline import diagnose_recording
    from transcend_lab.systems.cooling.identification import fit, ranking
    from transcend_lab.systems.cooling.identification.calibration import calibrate
    from transcend_lab.systems.cooling.identification.fault_models import fault_model

    path, meta = _independent_recording(tmp_path, "small_leak", 60.0)
    run = diagnose_recording(path)
    best = run.result.identification[0]
    assert best["fault"] == "Rleak-" and not best["rejected"], best
    assert best["size_interval"][0] <= 1.5 <= best["size_interval"][1]
    rec = run.recording
    onset, win, _ = ranking._window(rec, run.result, run.trace, ranking.WINDOW)
    cal = calibrate(rec, None, None)
    data = ranking._data(rec, cal, onset, win)
    start = fit.candidate_start(cal, fault_model("Rleak-", cal.opening), data, longer=False)
    assert start.cost < 1.1 * data.ybar.size, start.cost          # at the noise: ~350 on 380
    assert abs(start.start[2] - meta["fault"]["time"]) < 0.2       # the onset found, 15 s
