"""The evaluation grid on Dask distributed gives the serial table (docs/evaluation.md section 6).

Every run is seeded from its spec, so where it runs does not matter: a 2-worker
LocalCluster on 127.0.0.1 (started by the test and reached by address, or started
and shut down by the runner itself) returns the same rows as the serial loop, in
the same order, apart from the wall time.
"""

from __future__ import annotations

import multiprocessing

import pandas as pd
import pytest

from transcend_lab.lab.evaluation import build_grid, run_specs

distributed = pytest.importorskip("distributed")

# a small grid with every kind of row: nominal, several faults and sizes, and the plant
# draws 0-2 at m = 0.2 (draw 2 is one the testbed's steady-state solver misses today,
# so an error row is compared too while that lasts)
SPECS = build_grid(["nominal", "large_leak", "radiator_clog", "thermostat_stuck_open"],
                   sizes=(0.5, 1.0), noise=(1.0,), seeds=2, draws=3, mismatch=0.2,
                   duration=30.0)


@pytest.fixture(scope="module")
def serial() -> pd.DataFrame:
    return run_specs(SPECS, workers=0)


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a.drop(columns="wall_time_s"), b.drop(columns="wall_time_s"))


def test_serial_table_is_complete_and_sorted(serial: pd.DataFrame) -> None:
    assert list(serial["run_id"]) == list(range(len(SPECS)))
    assert set(serial["status"]) <= {"ok", "error"}
    assert (serial["status"] == "ok").sum() >= len(SPECS) // 2


def test_an_existing_two_worker_cluster_gives_the_serial_table(serial: pd.DataFrame) -> None:
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  scheduler_kwargs={"dashboard_address": ":0"}) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        table = run_specs(SPECS, scheduler=cluster.scheduler_address)
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
    _same(table, serial)


def test_the_runner_starts_and_shuts_down_its_own_cluster(serial: pd.DataFrame) -> None:
    table = run_specs(SPECS, workers=2)
    _same(table, serial)
    # the LocalCluster's worker processes are gone
    assert not [p for p in multiprocessing.active_children() if p.is_alive()]


def test_bad_engine_arguments() -> None:
    with pytest.raises(ValueError, match="workers"):
        run_specs(SPECS[:1], workers=-1)
    with pytest.raises(ValueError, match="scheduler"):
        run_specs(SPECS[:1], scheduler="127.0.0.1:8786")
