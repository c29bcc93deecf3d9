"""The SKAB testbed (docs/real_data.md sections 3, 5, 7), on the files of the local cache.

``$TRANSCEND_LAB_DATA`` points at a pre-filled cache (tests/conftest.py: the folder
``../shared/data/skab`` when it exists); a file that is not there skips its test with a
message, and nothing is ever downloaded here (``download=False``).
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from transcend_lab import datasets
from transcend_lab.lab.cli import main
from transcend_lab.lab.studies import real_data as rd
from transcend_lab.pipeline import diagnose_recording, resolve_model


def _skab(name: str):
    if datasets.cached(name) is None:
        pytest.skip(f"SKAB file {name!r} is not in the cache {datasets.cache_dir()} "
                    f"(set TRANSCEND_LAB_DATA to a folder holding it)")
    return datasets.skab(name, download=False)


# --------------------------------------------------------------------------- datasets
def test_names_paths_and_cache_folder(tmp_path, monkeypatch):
    assert datasets.skab_path("valve1/3") == "data/valve1/3.csv"
    assert datasets.skab_path("data/valve2/1.csv") == "data/valve2/1.csv"
    with pytest.raises(ValueError, match="'valve9/0' is not a SKAB file"):
        datasets.skab_path("valve9/0")
    assert len(datasets.skab_names()) == len(datasets.SKAB_SHA256) == 35
    monkeypatch.setenv("TRANSCEND_LAB_DATA", str(tmp_path))
    assert datasets.cache_dir() == tmp_path and datasets.cached("valve1/0") is None
    with pytest.raises(FileNotFoundError, match="not in the cache"):
        datasets.skab("valve1/0", download=False)
    bad = tmp_path / "data" / "valve1" / "0.csv"
    bad.parent.mkdir(parents=True)
    bad.write_text("not the benchmark\n")
    with pytest.raises(ValueError, match="SHA-256 .* does not match"):
        datasets.skab("valve1/0", download=False)


def test_cached_files_match_their_hashes():
    path = _skab("valve1/0")
    assert path.is_file() and path.parts[-2:] == ("valve1", "0.csv")


# --------------------------------------------------------------------------- diagnose
def test_diagnose_reads_the_native_file_and_never_the_labels(tmp_path, capsys):
    src = _skab("valve1/0")
    assert main(["diagnose", str(src), "--model", "skab", "--json"]) == 0
    with_labels = json.loads(capsys.readouterr().out)
    lines = src.read_text(encoding="utf-8-sig").splitlines()
    stripped = tmp_path / "logger.csv"      # as a logger writes it: no label columns
    stripped.write_text("\n".join(";".join(line.split(";")[:-2]) for line in lines) + "\n")
    assert main(["diagnose", str(stripped), "--model", "skab", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == with_labels
    assert "Rvalve_in+" in with_labels["candidates"]
    assert with_labels["detected_at"] is not None and with_labels["steps"]
    # labels that lie change nothing either
    lying = tmp_path / "lying.csv"
    lying.write_text("\n".join(lines[:1] + [line[:-7] + "1.0;1.0" for line in lines[1:]]) + "\n")
    assert main(["diagnose", str(lying), "--model", "skab", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == with_labels


def test_text_output_for_a_valve2_file(capsys):
    path = _skab("valve2/0")
    assert main(["diagnose", str(path), "--model", "skab"]) == 0
    out = capsys.readouterr()
    assert "first alarm at" in out.out and "Flow" in out.out and "Pressure" in out.out
    assert "Rvalve_out+" in out.out.splitlines()[-1]
    assert "nominal window = first 400 rows" in out.err


def test_sensors_and_nominal_window_follow_the_model_file():
    path = _skab("valve1/2")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = diagnose_recording(path, model=resolve_model("skab"))
    rec = run.recording
    assert rec.signals == ["Flow", "Pressure"] and rec.units == {"Flow": "L/min",
                                                                  "Pressure": "bar"}
    assert rec.nominal_window == (0.0, 417.0)       # the first 400 rows of the file
    assert rec.gaps == [(590.0, 666.0)]              # the 76 s gap, marked
    assert run.trace.sigma["Pressure"] >= 0.328 / np.sqrt(12)   # the quantisation floor


# --------------------------------------------------------------------------- targets
def test_false_alarms_on_the_anomaly_free_record():
    """Measured: 10.9 alarms per hour with the paper's residual (constant mean,
    per-sample noise) and 2.6 with the drift-robust one, against a design of 1 per
    hour (docs/signals.md section 12)."""
    path = _skab("anomaly-free/anomaly-free")
    v = rd.monitor_variants()
    before = rd.false_alarm_rate(path, v["paper"])
    after = rd.false_alarm_rate(path, v["drift-robust"])
    assert after["design_per_hour"] == pytest.approx(1.0)
    assert before["per_hour"] > 10.0
    assert after["per_hour"] <= 3.0, after


def test_valve_files_delay_and_candidates():
    """Every valve file in the cache: the first alarm within 60 s of the first labelled
    change point in most of them, and the true valve fault kept in those."""
    names = [n for n in rd.available() if n.startswith("valve")]
    if not names:
        pytest.skip("no SKAB valve file in the cache")
    df = rd.evaluate_files(names)
    assert len(df) == len(names)
    assert df["in_time"].mean() >= 0.7, df[["name", "delay"]]
    kept = df[df["in_time"]]["true_kept"]
    assert kept.mean() >= 0.85, df[["name", "delay", "candidates"]]


def test_the_operating_curve_matches_the_single_runs_and_keeps_the_records_events():
    """The curve's row at the shipped design is the plain false-alarm rate and valve
    evaluation; a threshold twelve times stricter keeps the anomaly-free record's alarms
    (measured: 7 and 7), so those are events of the record, not noise near the threshold.
    """
    path = _skab("anomaly-free/anomaly-free")
    names = [n for n in rd.available() if n.startswith("valve")]
    curve = rd.operating_curve(path, names, intervals=(7200.0, 86400.0))
    assert curve["design_per_hour"].tolist() == pytest.approx([1.0, 1.0 / 12.0])
    shipped = rd.false_alarm_rate(path)
    assert curve["alarms"].iloc[0] == shipped["n_alarms"]
    if names:
        table = rd.evaluate_files(names)
        assert curve["in_time"].iloc[0] == int(table["in_time"].sum())
        assert curve["valve_files"].iloc[0] == len(names)
    assert curve["alarms"].iloc[1] >= curve["alarms"].iloc[0] - 1
    with pytest.raises(ValueError, match="intervals"):
        rd.operating_curve(path, names, intervals=(0.0,))


def test_a_file_that_cannot_be_read_is_a_row_with_its_error(tmp_path):
    """One broken file in a study over many: its row says why, the others go on."""
    src = _skab("valve1/0")
    folder = tmp_path / "valve1"
    folder.mkdir()
    lines = src.read_text(encoding="utf-8-sig").splitlines()
    broken = folder / "99.csv"                 # an empty flow reading: data row 500
    cells = lines[501].split(";")
    cells[8] = ""
    broken.write_text("\n".join(lines[:501] + [";".join(cells)] + lines[502:]) + "\n")
    row = rd.evaluate_file(broken)
    assert row["error"] is not None and "column 'Flow', row 500 (line 502)" in row["error"]
    assert row["name"] == "valve1/99" and not row["in_time"] and row["true_kept"] is False
    good = rd.evaluate_file(src)
    assert good["error"] is None and good["in_time"]


def test_diagnose_of_a_declared_system_does_not_load_the_cooling_simulator(tmp_path):
    """The command's start-up is most of its time on a SKAB file (bench/bench_skab.py,
    target 2 s): a system declared in a file needs neither the cooling testbed's
    ``scipy.signal`` nor the identification's ``scipy.stats`` (about 2 s of imports
    together on a loaded 2-core machine).  A hand-written file in SKAB's layout."""
    import subprocess
    import sys

    rng = np.random.default_rng(0)
    head = ("datetime;Accelerometer1RMS;Accelerometer2RMS;Current;Pressure;Temperature;"
            "Thermocouple;Voltage;Volume Flow RateRMS")
    rows = [head] + [
        f"2020-03-09 10:{k // 60:02d}:{k % 60:02d};0.2;0.3;1.5;"
        f"{0.33 * round(rng.normal(0.8, 0.2) / 0.33):.3f};70.0;25.0;230.0;"
        f"{round(rng.normal(32.0 - 4.0 * (k >= 500), 0.6)):.1f}" for k in range(900)]
    path = tmp_path / "logger.csv"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    code = ("import sys\nfrom transcend_lab.lab.cli import main\n"
            f"rc = main(['diagnose', {str(path)!r}, '--model', 'skab'])\n"
            "print(rc, [m for m in ('scipy.signal', 'scipy.stats') if m in sys.modules])\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    last = run.stdout.strip().splitlines()[-1]
    assert last == "0 []", (last, run.stdout[-2000:])
    assert "first alarm at" in run.stdout
