"""``transcend-lab evaluate``: the quick sweep's smoke, its files, and bad arguments.

The smoke runs the quick grid reduced to one run per scenario (size 1, one seed, one
draw, 30 s recordings) in this process: every scenario, every output file, every
metrics key.  Bad arguments exit with status 2 and one line on stderr.
"""

from __future__ import annotations

import json
import re
import socket
from pathlib import Path

import pytest

from transcend_lab.lab.cli import main
from transcend_lab.lab.evaluation import read_runs
from transcend_lab.lab.evaluation.grid import default_scenarios

KEYS = ("runs", "true_fault_kept_rate", "false_positive_rate", "false_negative_rate",
        "mean_candidates", "exact_rate", "mean_detection_time_s", "mean_isolation_time_s",
        "utility", "per_scenario", "confusion")


def test_quick_smoke_covers_every_scenario_and_writes_every_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    names = default_scenarios()            # the default model's faults and nominal
    out = tmp_path / "quick"
    status = main(["evaluate", "--quick", "--seeds", "1", "--draws", "1", "--sizes", "1",
                   "--pre-fault", "10", "--duration", "30", "--workers", "0", "--no-progress",
                   "-o", str(out)])
    assert status == 0
    printed = capsys.readouterr().out
    for name in names:
        assert name in printed
    assert "overall" in printed and "lost runs" in printed
    m = json.loads((out / "metrics.json").read_text())
    for key in KEYS:
        assert key in m, key
    assert m["runs"] == len(names)
    assert set(m["per_scenario"]) == set(names)
    for key in ("true_fault_kept_rate", "false_positive_rate", "false_negative_rate",
                "exact_rate", "utility"):
        assert m[key] is None or 0.0 <= m[key] <= 1.0, key
    assert m["settings"]["quick"] is True and m["settings"]["engine"] == "serial"
    runs = read_runs(out)
    assert len(runs) == len(names) and list(runs["run_id"]) == list(range(len(runs)))
    assert set(runs["scenario"]) == set(names)
    for name in ("runs.parquet", "draws.csv", "lost_runs.csv", "kept_and_size.png",
                 "times.png", "confusion.png", "accuracy_vs_size.png",
                 "accuracy_vs_noise.png", "detection_vs_effect.png", "lost_by_rule.png"):
        assert (out / name).exists(), name
    assert (runs["status"] == "ok").all(), runs.loc[runs["status"] != "ok", "error"].tolist()
    faulty = runs[runs["fault"].notna()]
    assert len(faulty) == len(names) - 1 and faulty["effect_h"].notna().all()
    assert runs.loc[runs["fault"].isna(), "effect_h"].isna().all()


def test_first_draw_and_seed_choose_plants_and_noise_not_used_before(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "held_out"
    status = main(["evaluate", "--scenarios", "large_leak", "--seeds", "1", "--draws", "2",
                   "--sizes", "1", "--noise", "1", "--pre-fault", "10", "--duration", "30",
                   "--first-draw", "7",
                   "--first-seed", "3", "--workers", "0", "--no-progress", "-o", str(out)])
    assert status == 0
    runs = read_runs(out)
    assert sorted(runs["draw"]) == [7, 8] and set(runs["seed"]) == {3}
    m = json.loads((out / "metrics.json").read_text())
    assert (m["settings"]["first_draw"], m["settings"]["first_seed"]) == (7, 3)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.parametrize("args, message", [
    (["--scenarios", "no_such_scenario"], "unknown scenario 'no_such_scenario'"),
    (["--mismatch", "0.95"], "mismatch: expected a number in [0, 0.9]"),
    (["--mismatch", "-0.1"], "mismatch: expected a number in [0, 0.9]"),
    (["--seeds", "0"], "seeds: expected an int >= 1"),
    (["--first-draw", "-1"], "first_draw: expected an int >= 0"),
    (["--duration", "20"], "duration: expected more than the fault time 30 s"),
    (["--sizes", "0"], "sizes: expected positive numbers"),
    (["--workers", "-1"], "--workers: expected an int >= 0"),
    (["--scheduler", "localhost"], "expected an address tcp://HOST:PORT"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "not allowed with"),
    ([], "the following arguments are required: -o"),
])
def test_bad_arguments_exit_2_with_one_line(args: list[str], message: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["evaluate", "--quick", "--no-progress", *args]
    if "-o" not in message:
        argv += ["-o", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    # argparse's own errors name the subcommand: "transcend-lab evaluate: error: ..."
    assert len(err) == 1 and re.match(r"transcend-lab( evaluate)?: error: ", err[0]), err
    assert message in err[0]
    assert not (tmp_path / "out").exists()


def test_an_unreachable_scheduler_exits_2_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    assert main(["evaluate", "--quick", "--no-progress", "--scheduler", address,
                 "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"transcend-lab: error: scheduler: cannot reach {address}")
    assert not (tmp_path / "out").exists()


def test_the_model_with_every_fault_evaluates_the_extended_scenarios(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "all"
    assert main(["evaluate", "--model", "cooling_all", "--scenarios", "air_charge_loss",
                 "--seeds", "1", "--draws", "1", "--sizes", "1", "--duration", "40",
                 "--workers", "0", "--no-progress", "-o", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["settings"]["model"] == "cooling_all"
    assert m["per_scenario"]["air_charge_loss"]["true_fault_kept_rate"] == 1.0
    # the default model cannot name the fault: the run is not counted as kept or lost
    capsys.readouterr()
    out2 = tmp_path / "default"
    assert main(["evaluate", "--scenarios", "air_charge_loss", "--seeds", "1", "--draws", "1",
                 "--sizes", "1", "--duration", "40", "--workers", "0", "--no-progress",
                 "-o", str(out2)]) == 0
    m2 = json.loads((out2 / "metrics.json").read_text())
    assert m2["settings"]["model"] == "cooling"
    assert m2["per_scenario"]["air_charge_loss"]["true_fault_kept_rate"] is None
