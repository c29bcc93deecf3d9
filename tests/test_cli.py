"""Tests of the ``transcend-lab`` command line (exit codes, messages, wiring)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from transcend_lab import reports, testbed
from transcend_lab.lab import cli
from transcend_lab.lab.reports import NotebookResult


class FakeRecording:
    def __init__(self, scenario: str, seed: int) -> None:
        self.scenario, self.seed = scenario, seed

    def to_csv(self, path) -> None:
        path = Path(path)
        path.write_text("time,T1\n0.0,80.0\n")
        path.with_suffix(".json").write_text(json.dumps({"scenario": self.scenario,
                                                         "seed": self.seed}))


@pytest.fixture
def fake_testbed(monkeypatch):
    calls = []

    def simulate(name, seed=0, **overrides):
        calls.append((name, seed))
        return FakeRecording(name, seed)

    monkeypatch.setattr(testbed, "simulate", simulate, raising=False)
    monkeypatch.setattr(testbed, "SCENARIOS", ("nominal", "large_leak"), raising=False)
    return calls


def test_simulate_writes_csv_and_sidecar(tmp_path, fake_testbed, capsys):
    out = tmp_path / "sub" / "rec.csv"
    assert cli.main(["simulate", "large_leak", "-o", str(out), "--seed", "7"]) == 0
    assert fake_testbed == [("large_leak", 7)]
    assert out.read_text().startswith("time,")
    assert json.loads(out.with_suffix(".json").read_text()) == {"scenario": "large_leak",
                                                                 "seed": 7}
    assert "rec.csv" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "nope", "-o", "x.csv"], "unknown scenario 'nope'"),
    (["simulate", "nominal", "-o", "x.txt"], "ending in .csv"),
    (["simulate", "nominal"], "-o"),
    (["simulate", "nominal", "-o", "x.csv", "--seed", "abc"], "--seed"),
    (["frobnicate"], "invalid choice"),
    ([], "COMMAND"),
])
def test_user_errors_exit_2_with_one_line(argv, needle, fake_testbed, capsys, tmp_path,
                                          monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("transcend-lab")
    assert needle in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # nothing written


def test_reproduce_unknown_notebook_exits_2(capsys):
    assert cli.main(["reproduce", "no_such_notebook_xyz"]) == 2
    err = capsys.readouterr().err
    assert "no_such_notebook_xyz" in err and err.count("\n") == 1


def test_reproduce_lists_failures_and_exits_1(monkeypatch, tmp_path, capsys):
    seen = {}

    def fake_run(names, smoke, reports_dir, seed, log, timeout, download):
        seen.update(names=names, smoke=smoke, reports_dir=reports_dir, seed=seed)
        assert download is False  # only with --download
        assert timeout == cli.REPRODUCE_CELL_TIMEOUT  # a lost kernel message cannot hang it
        log("running ...")
        return [NotebookResult("01_a", True, 1.0, tmp_path / "01_a"),
                NotebookResult("02_b", False, 2.0, tmp_path / "02_b", error="cell 3: KeyError")]

    monkeypatch.setattr(reports, "run_notebooks", fake_run)
    code = cli.main(["reproduce", "--smoke", "01", "02", "--reports-dir", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 1
    assert seen == {"names": ["01", "02"], "smoke": True, "reports_dir": tmp_path, "seed": 0}
    assert "1 of 2 notebooks ok" in out
    assert "02_b: cell 3: KeyError" in err and "01_a:" not in err


def test_reproduce_with_a_notebook_skipped_for_its_data_exits_0(monkeypatch, tmp_path,
                                                                capsys):
    seen = {}

    def fake_run(names, **kw):
        seen.update(kw)
        return [NotebookResult("01_a", True, 1.0, tmp_path),
                NotebookResult("09_r", False, 0.0, tmp_path, skipped="SKAB file(s) missing")]

    monkeypatch.setattr(reports, "run_notebooks", fake_run)
    assert cli.main(["reproduce", "--download"]) == 0
    out, err = capsys.readouterr()
    assert seen["download"] is True
    assert "1 of 2 notebooks ok, 1 skipped" in out
    assert "skipped 09_r: SKAB file(s) missing" in err and "failed" not in err


def test_reproduce_all_ok_exits_0(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(reports, "run_notebooks", lambda names, **kw: [
        NotebookResult("01_a", True, 1.0, tmp_path)])
    assert cli.main(["reproduce"]) == 0
    assert "1 of 1 notebooks ok" in capsys.readouterr().out


def test_every_subcommand_is_one_function_pair():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert {"reproduce", "simulate", "diagnose"} <= set(sub.choices)
    for name, p in sub.choices.items():
        assert p.get_default("handler").__name__ == f"cmd_{name}"


def test_console_script_help_runs():
    exe = Path(sys.executable).with_name("transcend-lab")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "transcend_lab.lab.cli"]
    proc = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "reproduce" in proc.stdout and "simulate" in proc.stdout


@pytest.mark.skipif(not hasattr(testbed, "SCENARIOS"), reason="testbed not written yet")
def test_simulate_real_nominal(tmp_path):
    out = tmp_path / "nominal.csv"
    assert cli.main(["simulate", "nominal", "-o", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["time", "T1", "T2", "P1", "P2"]
    assert json.loads(out.with_suffix(".json").read_text())["sample_time"] == 0.02


# --------------------------------------------------------------------------- diagnose
def test_diagnose_passes_path_and_flag_and_keeps_stdout_pure(monkeypatch, capsys, tmp_path):
    """Stray prints during the run go to stderr; stdout is what run_diagnose writes."""
    seen = []

    def fake_run(path, as_json=False, *, stdout=None, stderr=None, assumptions="robust",
                 identify=True):
        seen.append((path, as_json) if identify else (path, as_json, "no-identify"))
        assert assumptions == "robust"
        print("stray chatter")  # e.g. a library that prints
        stdout.write('{"detected_at": null, "steps": [], "candidates": []}\n')
        return 0

    monkeypatch.setattr(cli, "run_diagnose", fake_run)
    rec = tmp_path / "r.csv"
    assert cli.main(["diagnose", str(rec), "--json"]) == 0
    out, err = capsys.readouterr()
    assert seen == [(rec, True)]
    assert json.loads(out) == {"detected_at": None, "steps": [], "candidates": []}
    assert out.count("\n") == 1 and "stray chatter" in err
    assert cli.main(["diagnose", str(rec)]) == 0 and seen[-1] == (rec, False)
    assert cli.main(["diagnose", str(rec), "--no-identify"]) == 0
    assert seen[-1] == (rec, False, "no-identify")


def test_diagnose_exit_status_is_run_diagnose_status(monkeypatch, capsys):
    monkeypatch.setattr(cli, "run_diagnose", lambda path, as_json=False, **kw: 2)
    assert cli.main(["diagnose", "x.csv"]) == 2
    assert cli.main(["diagnose"]) == 2  # missing PATH: argparse, one line
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "PATH.csv" in err


@pytest.mark.skipif(not (Path(__file__).parents[1] / "data" / "large_leak.csv").exists(),
                    reason="data/large_leak.csv not generated")
def test_console_script_diagnose_json_on_large_leak():
    """The installed script: one JSON object on stdout, the leak among the candidates."""
    data = Path(__file__).parents[1] / "data" / "large_leak.csv"
    exe = Path(sys.executable).with_name("transcend-lab")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "transcend_lab.lab.cli"]
    proc = subprocess.run(cmd + ["diagnose", str(data), "--json"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    obj = json.loads(proc.stdout)
    assert set(obj) == {"detected_at", "steps", "candidates", "identification"}
    assert obj["identification"][0]["fault"] == "Rleak-"
    # the sidecar (docs/formats.md section 2): the leak starts at 10 s; the first alarm follows it
    assert 10.0 <= obj["detected_at"] <= 11.0
    assert "Rleak-" in obj["candidates"]
    assert [s["step"] for s in obj["steps"]] == list(range(len(obj["steps"])))
