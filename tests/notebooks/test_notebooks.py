"""Run every notebook in ``notebooks/`` headless (papermill, smoke mode) and check its numbers.

For each ``notebooks/NAME.ipynb``: execute it with ``seed=0, smoke=True`` and
``report_dir`` in a temporary folder (kernel ``python3``, project root as working
directory, the same code path as ``transcend-lab reproduce``), then assert that

* every cell ran,
* it saved at least one PNG figure into its report folder,
* its ``metrics.json`` matches ``tests/notebooks/reference/NAME.json``: a mapping
  ``key -> {"value": v, "rel": r} | {"value": v, "abs": a} | {"equals": v} |
  {"min": a, "max": b}`` (see ``transcend_lab.lab.reports.compare_metrics``).  A
  notebook without a reference file fails.

Run only these: ``python -m pytest -m notebook tests/notebooks``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from transcend_lab import reports
from transcend_lab.core.paths import NOTEBOOKS_DIR

REFERENCE_DIR = Path(__file__).resolve().parent / "reference"
NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
#: Per-cell timeout (s): smoke cells take seconds, so a cell still running after this
#: is a lost kernel message; ``run_notebook`` then runs the notebook once more on a
#: fresh kernel, and a second hang fails the test instead of the CI job.
CELL_TIMEOUT = 120


@pytest.mark.notebook
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_smoke_mode_and_matches_reference(path: Path, tmp_path: Path) -> None:
    _skip_without_data(path)
    reference_file = REFERENCE_DIR / f"{path.stem}.json"
    assert reference_file.exists(), f"{path.name} has no reference values: write {reference_file}"
    reference = json.loads(reference_file.read_text())
    assert isinstance(reference, dict) and reference, f"{reference_file}: empty reference"

    folder = tmp_path / path.stem
    result = reports.run_notebook(path, folder, seed=0, smoke=True, timeout=CELL_TIMEOUT)

    assert result.ok, f"{path.name} failed: {result.error} (executed copy: {folder})"
    pngs = sorted(p.name for p in folder.glob("*.png"))
    assert pngs, f"{path.name} saved no PNG figure into its report_dir"
    assert (folder / f"{path.stem}.html").exists()
    metrics = reports.load_metrics(folder)
    problems = reports.compare_metrics(metrics, reference)
    assert not problems, f"{path.name}: metrics differ from {reference_file.name}:\n  " + \
        "\n  ".join(problems)


def _skip_without_data(path: Path) -> None:
    """A notebook on benchmark data (metadata ``transcend_lab.requires_skab``) is skipped,
    with a message, when a file it needs is not in the data cache (docs/real_data.md
    section 3); nothing is downloaded in tests."""
    from transcend_lab import datasets

    missing = datasets.missing_for_notebook(path)
    if missing:
        pytest.skip(f"{path.name}: SKAB file(s) {missing} not in the cache "
                    f"{datasets.cache_dir()} (set TRANSCEND_LAB_DATA)")


def test_every_reference_file_has_a_notebook() -> None:
    stems = {p.stem for p in NOTEBOOKS}
    orphans = sorted(p.name for p in REFERENCE_DIR.glob("*.json") if p.stem not in stems)
    assert not orphans, f"reference files without a notebook: {orphans}"
