"""Tests of transcend_lab.lab.reports: record/savefig inside a report, the papermill runner,
the index."""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import nbformat
import numpy as np
import pytest
from matplotlib.figure import Figure

from transcend_lab import reports
from transcend_lab.core.symbols import Sym


@pytest.fixture(autouse=True)
def _no_active_report(monkeypatch):
    monkeypatch.setattr(reports, "_active", None)


def _png_chunks(path: Path) -> list[tuple[bytes, bytes]]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, pos = [], 8
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF
        chunks.append((kind, body))
        pos += 12 + length
    return chunks


def _figure() -> Figure:
    fig = Figure(figsize=(3, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1, 2], [0, 1, 4])
    ax.set_title(r"$g_k$")
    return fig


# --------------------------------------------------------------------------- record
def test_record_converts_numpy_and_merges(tmp_path):
    folder = reports.open_report(tmp_path / "r")
    assert folder == (tmp_path / "r").resolve() and folder.is_dir()
    assert reports.record("a", np.float32(0.25)) == 0.25
    assert reports.record("b", np.arange(3)) == [0, 1, 2]
    assert reports.record("c", {"x": np.int64(7), "s": Sym.MINUS, "t": (1, np.bool_(True))}) \
        == {"x": 7, "s": "-", "t": [1, True]}
    reports.record("a", 3)  # replaces
    data = json.loads((folder / "metrics.json").read_text())
    assert data == {"a": 3, "b": [0, 1, 2], "c": {"s": "-", "t": [1, True], "x": 7}}
    assert type(data["a"]) is int


def test_record_nan_becomes_null_with_warning(tmp_path):
    reports.open_report(tmp_path)
    with pytest.warns(UserWarning, match="delay"):
        assert reports.record("delay", float("nan")) is None
    assert json.loads((tmp_path / "metrics.json").read_text()) == {"delay": None}


def test_open_report_starts_fresh_metrics(tmp_path):
    reports.open_report(tmp_path)
    reports.record("old", 1)
    reports.open_report(tmp_path)
    assert reports.load_metrics(tmp_path) == {}


def test_open_report_relative_to_project_root(tmp_path, monkeypatch):
    monkeypatch.setattr(reports, "PROJ_ROOT", tmp_path)
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    folder = reports.open_report("reports/01_x")
    assert folder == (tmp_path / "reports" / "01_x").resolve()


@pytest.mark.parametrize("bad, exc", [(3, TypeError), ("", ValueError), (None, TypeError)])
def test_open_report_rejects_bad_dir(bad, exc):
    with pytest.raises(exc, match="report_dir"):
        reports.open_report(bad)


def test_record_needs_an_open_report_and_valid_input(tmp_path):
    with pytest.raises(RuntimeError, match="open_report"):
        reports.record("a", 1)
    reports.open_report(tmp_path)
    with pytest.raises(TypeError, match="key"):
        reports.record(3, 1)
    with pytest.raises(ValueError, match="key"):
        reports.record(" ", 1)
    with pytest.raises(TypeError, match="obj"):
        reports.record("obj", object())


# --------------------------------------------------------------------------- savefig
def test_savefig_is_deterministic_png_without_software_tag(tmp_path):
    reports.open_report(tmp_path)
    first = reports.savefig(_figure(), "fig.png").read_bytes()
    second = reports.savefig(_figure(), "fig.png").read_bytes()
    assert first == second
    chunks = _png_chunks(tmp_path / "fig.png")
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND"
    text = [body for kind, body in chunks if kind in (b"tEXt", b"iTXt", b"zTXt")]
    assert not any(b"Software" in t or b"matplotlib" in t for t in text), text
    width, height = struct.unpack(">II", chunks[0][1][:8])
    assert 200 < width < 400 and 150 < height < 300  # 3x2 in at 110 dpi, tight bbox


def test_savefig_adds_png_suffix_and_saves_svg_without_date(tmp_path):
    reports.open_report(tmp_path)
    assert reports.savefig(_figure(), "noext").name == "noext.png"
    svg = reports.savefig(_figure(), "f.svg").read_text()
    assert "<dc:date>" not in svg


@pytest.mark.parametrize("name, exc", [("sub/fig.png", ValueError), ("f.jpg", ValueError),
                                       (3, TypeError)])
def test_savefig_rejects_bad_names(tmp_path, name, exc):
    reports.open_report(tmp_path)
    with pytest.raises(exc, match="name"):
        reports.savefig(_figure(), name)


def test_savefig_needs_figure_and_report(tmp_path):
    with pytest.raises(RuntimeError):
        reports.savefig(_figure(), "a.png")
    reports.open_report(tmp_path)
    with pytest.raises(TypeError, match="fig"):
        reports.savefig("not a figure", "a.png")


# --------------------------------------------------------------------------- compare_metrics
def test_compare_metrics_all_forms():
    ref = {"_comment": "ignored",
           "g": {"value": 0.01538, "rel": 0.01},
           "v": {"value": [1.0, 2.0], "abs": 0.1},
           "n": {"equals": [1, "+"]},
           "r": {"min": 0.9, "max": 1.1},
           "lo": {"min": 0}}
    ok = {"g": 0.0155, "v": [1.05, 1.95], "n": [1, "+"], "r": [0.95, 1.05], "lo": 3, "x": 1}
    assert reports.compare_metrics(ok, ref) == []
    bad = {"g": 0.0160, "v": [1.05, 2.2], "n": [1, "-"], "r": [0.95, 1.2], "lo": -1}
    problems = reports.compare_metrics(bad, ref)
    assert len(problems) == 5, problems
    assert any(p.startswith("v[1]") for p in problems)
    assert any(p.startswith("r[1]") and "above max" in p for p in problems)
    assert reports.compare_metrics({}, {"g": {"equals": 1}}) == ["g: missing from metrics.json"]
    assert reports.compare_metrics({"g": "x"}, {"g": {"value": 1, "rel": 0.1}}) \
        == ["g: expected a number, got 'x'"]
    with pytest.raises(ValueError, match="'g'"):
        reports.compare_metrics({"g": 1}, {"g": {"approx": 1}})


# --------------------------------------------------------------------------- runner
def _notebook(cells: list[str], params: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    p = nbformat.v4.new_code_cell(params)
    p.metadata["tags"] = ["parameters"]
    nb.cells = [nbformat.v4.new_markdown_cell("# test $x^2$"), p] + \
        [nbformat.v4.new_code_cell(c) for c in cells]
    return nb


PARAMS = 'seed: int = 0\nsmoke: bool = False\nreport_dir: str = "reports/x"\n'


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """Run two tiny notebooks once (one good, one failing) with MPLBACKEND=Agg set."""
    base = tmp_path_factory.mktemp("runner")
    nbdir, out = base / "notebooks", base / "reports"
    nbdir.mkdir()
    good = _notebook([
        "import matplotlib.pyplot as plt\nfrom transcend_lab import reports\n"
        "reports.open_report(report_dir)\nreports.record('smoke', smoke)\n"
        "reports.record('seed', seed)",
        "import os\nreports.record('cwd', os.getcwd())\n"
        "fig, ax = plt.subplots()\nax.plot([1, 2, 3])\nreports.savefig(fig, 'fig1.png')",
    ], PARAMS)
    bad = _notebook(["from transcend_lab import reports\nreports.open_report(report_dir)\n"
                     "reports.record('before', 1)", "raise ValueError('boom: x must be > 0')",
                     "reports.record('after', 1)"], PARAMS)
    nbformat.write(good, nbdir / "a_good.ipynb")
    nbformat.write(bad, nbdir / "b_bad.ipynb")
    mp = pytest.MonkeyPatch()
    mp.setenv("MPLBACKEND", "Agg")
    try:
        results = reports.run_notebooks(None, smoke=True, reports_dir=out, notebooks_dir=nbdir,
                                        seed=3, timeout=120)
    finally:
        mp.undo()
    return results, out


def test_runner_runs_all_and_collects_failures(ran):
    results, out = ran
    assert [r.name for r in results] == ["a_good", "b_bad"]
    good, bad = results
    assert good.ok and good.error is None
    assert not bad.ok and "ValueError" in bad.error and "boom" in bad.error
    assert bad.metrics == {"before": 1}  # the cell after the failure did not run
    assert (out / "b_bad" / "b_bad.ipynb").exists() and (out / "b_bad" / "b_bad.html").exists()


def test_runner_passes_parameters_and_project_root_cwd(ran):
    results, out = ran
    good = results[0]
    assert good.metrics["smoke"] is True and good.metrics["seed"] == 3
    assert Path(good.metrics["cwd"]) == reports.PROJ_ROOT
    assert good.figures == ("fig1.png",)
    run = json.loads((out / "a_good" / "run.json").read_text())
    assert run["ok"] is True and run["smoke"] is True


def test_runner_output_has_inline_figure_despite_agg_and_offline_html(ran):
    _, out = ran
    nb = nbformat.read(out / "a_good" / "a_good.ipynb", as_version=4)
    mimes = [set(o.get("data", {})) for c in nb.cells if c.cell_type == "code"
             for o in c.get("outputs", [])]
    assert any("image/png" in m for m in mimes), mimes
    html = (out / "a_good" / "a_good.html").read_text()
    assert "data:image/png;base64," in html
    assert "html-manager" not in html and "unpkg.com" not in html


def test_index_lists_reports_figures_metrics_and_failures(ran):
    _, out = ran
    index = (out / "index.html").read_text()
    assert 'href="a_good/a_good.html"' in index and 'src="a_good/fig1.png"' in index
    assert "failed: cell" in index and "boom" in index
    assert "<td>seed</td><td class=\"v\">3</td>" in index
    assert "<script" not in index


def test_widget_outputs_replaced_in_offline_html():
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("w")
    cell.outputs = [nbformat.v4.new_output("display_data", data={
        "application/vnd.jupyter.widget-view+json": {"model_id": "abc", "version_major": 2,
                                                      "version_minor": 0},
        "text/plain": "interactive(children=(...))"})]
    nb.cells = [cell]
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    clean = reports._offline_notebook(nb)
    assert "widgets" not in clean.metadata and "widgets" in nb.metadata
    assert set(clean.cells[0].outputs[0].data) == {"text/html"}
    assert "JupyterLab" in clean.cells[0].outputs[0].data["text/html"]


def test_unknown_name_raises_before_running(tmp_path):
    (tmp_path / "01_alpha.ipynb").write_text("{}")
    (tmp_path / "02_beta.ipynb").write_text("{}")
    (tmp_path / "02_bravo.ipynb").write_text("{}")
    assert reports._resolve_names(["01", "02_beta.ipynb"], tmp_path) == ["01_alpha", "02_beta"]
    with pytest.raises(ValueError, match="not a notebook"):
        reports.run_notebooks(["zz"], reports_dir=tmp_path / "r", notebooks_dir=tmp_path)
    with pytest.raises(ValueError, match="several"):
        reports._resolve_names(["02"], tmp_path)


def test_code_errors_are_not_retried_but_kernel_timeouts_are(ran, tmp_path):
    import json

    results, out = ran
    # the failing notebook's own ValueError: run once
    assert json.loads((out / "b_bad" / "run.json").read_text())["attempts"] == 1
    # a cell that outlives the timeout is a kernel failure: one more run, then reported
    nb = _notebook(["import time\ntime.sleep(30)"], PARAMS)
    path = tmp_path / "slow.ipynb"
    nbformat.write(nb, path)
    res = reports.run_notebook(path, tmp_path / "slow", smoke=True, timeout=1, retries=1)
    assert not res.ok and "Timeout" in res.error
    assert json.loads((tmp_path / "slow" / "run.json").read_text())["attempts"] == 2
    with pytest.raises(ValueError, match="retries"):
        reports.run_notebook(path, tmp_path / "x", retries=-1)


def test_tex_to_mathml_replaces_every_equation_outside_code() -> None:
    from transcend_lab.lab.reports import tex_to_mathml

    md = ("Inline $g_k \\ge h$ and display\n\n$$\\min_h\\ h^\\mathsf{T} h$$\n\n"
          "but `$not math$` and\n```\n$x$\n```\nand a price of 5 $ stays.")
    out = tex_to_mathml(md)
    assert out.count("<math") == 2 and 'display="block"' in out
    assert "`$not math$`" in out and "```\n$x$\n```" in out
    assert "$g_k" not in out and "$$" not in out
    assert "_" not in out.split("<math", 1)[1].split("</math>", 1)[0]  # no markdown emphasis
    with pytest.raises(TypeError, match="markdown"):
        tex_to_mathml(None)


def test_index_follows_the_paper_and_keeps_unknown_notebooks(tmp_path: Path) -> None:
    def figure(folder: Path, name: str) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        fig = Figure(figsize=(1, 1))
        fig.savefig(folder / name)

    nb = {"cells": [{"cell_type": "code", "id": "abc123", "metadata": {}, "outputs": [],
                     "source": 'reports.savefig(fig, "fig2.png")'}], "metadata": {},
          "nbformat": 4, "nbformat_minor": 5}
    f02 = tmp_path / "02_glr_noisy_steps"
    figure(f02, "fig2.png")
    figure(f02, "delay_vs_snr.png")
    (f02 / "02_glr_noisy_steps.ipynb").write_text(json.dumps(nb))
    (f02 / "metrics.json").write_text(json.dumps({"fig2_snrs": [2, 1, 0.5],
                                                  "fig2_delays": [7, 16, 126]}))
    f04 = tmp_path / "04_large_leak"
    figure(f04, "fig5a_transient.png")
    (f04 / "metrics.json").write_text(json.dumps({"detected_at": 10.02}))
    f07 = tmp_path / "07_evaluation"  # a notebook the index does not know
    figure(f07, "confusion.png")
    (f07 / "run.json").write_text(json.dumps({"ok": True, "seed": 0, "smoke": True,
                                              "seconds": 1.0}))
    text = reports.write_index(tmp_path).read_text()
    assert text.index("<h3>Fig. 2</h3>") < text.index("<h3>Fig. 5(a)</h3>")
    assert "alarms [7, 16, 126] samples after the change" in text
    assert "First alarm at 10.02 s" in text
    assert 'href="02_glr_noisy_steps/02_glr_noisy_steps.html#cell-id=abc123"' in text
    extras = text.split('<h2 id="02_glr_noisy_steps">', 1)[1]
    assert "delay_vs_snr.png" in extras and 'src="02_glr_noisy_steps/fig2.png"' not in extras
    assert '<h2 id="07_evaluation">' in text and "07_evaluation/confusion.png" in text
    assert "Fig. 1" not in text  # no image, no entry


def _needs_skab(nbdir: Path, name: str = "c_real") -> Path:
    nb = _notebook(["raise RuntimeError('a skipped notebook must not run')"], PARAMS)
    nb.metadata["transcend_lab"] = {"requires_skab": ["valve1/0"]}
    path = nbdir / f"{name}.ipynb"
    nbformat.write(nb, path)
    return path


def test_a_notebook_without_its_benchmark_data_is_skipped_with_the_reason(
        tmp_path, monkeypatch):
    """Without the SKAB files in the cache (and without ``download``) the notebook is not
    run: the result, its run.json and the index say why; with ``download`` the files are
    fetched first, and a failed fetch (no network) is a skip with pooch's error."""
    from transcend_lab import datasets

    nbdir, out, cache = tmp_path / "notebooks", tmp_path / "reports", tmp_path / "cache"
    nbdir.mkdir()
    _needs_skab(nbdir)
    monkeypatch.setenv("TRANSCEND_LAB_DATA", str(cache))
    lines: list[str] = []
    (res,) = reports.run_notebooks(None, reports_dir=out, notebooks_dir=nbdir, log=lines.append)
    assert not res.ok and res.error is None
    assert "valve1/0" in res.skipped and str(cache) in res.skipped
    assert "--download" in res.skipped and "TRANSCEND_LAB_DATA" in res.skipped
    run = json.loads((out / "c_real" / "run.json").read_text())
    assert run["ok"] is False and run["skipped"] == res.skipped
    assert "skipped: SKAB file(s)" in (out / "index.html").read_text()
    assert any("c_real: skipped" in line for line in lines)

    def offline(name, download=True):
        raise ConnectionError("no route to raw.githubusercontent.com")

    monkeypatch.setattr(datasets, "skab", offline)
    (res,) = reports.run_notebooks(None, reports_dir=out, notebooks_dir=nbdir, download=True)
    assert res.skipped.startswith("SKAB file 'valve1/0' could not be fetched")
    assert "ConnectionError: no route" in res.skipped

    fetched = []

    def fake_fetch(name, download=True):  # puts the file where the cache looks for it
        target = cache / datasets.skab_path(name)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text("datetime;x\n")
        fetched.append(name)
        return target

    monkeypatch.setattr(datasets, "skab", fake_fetch)
    (res,) = reports.run_notebooks(None, reports_dir=out, notebooks_dir=nbdir, download=True,
                                   timeout=120)
    assert fetched == ["valve1/0"] and res.skipped is None
    assert not res.ok and "a skipped notebook must not run" in res.error  # it ran
