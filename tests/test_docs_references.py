"""Every reference a reader meets resolves inside the repository.

The package, notebooks, tests, benchmarks and the README may cite only files that
exist in the repository (``docs/NAME.md``, ``README.md``...), and a cited section
(``docs/NAME.md section 3``, ``sections 2 and 5``, ``sections 2-4``) must be a
numbered heading of that file.  Notes that were never part of the repository (a
"research note", "note 3.8", a source tag such as "(S13)") fail the test wherever
they appear.  The constants' source keys (``[Chevrolet-1971]``) must be defined in
the references section of docs/cooling_model.md, and its parameter table must show
the values and units of the code.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import fields
from pathlib import Path

import pytest

from transcend_lab.core.paths import PROJ_ROOT
from transcend_lab.systems.cooling.constants import PlantParams

HERE = Path(__file__).resolve()
SCANNED = ("transcend_lab", "notebooks", "tests", "bench", "docs")
MD_REF = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.md)\b")
SECTION_REF = re.compile(
    r"((?:[\w-]+/)*[\w-]+\.md)[,:]?\s+(?:section|sections|§)\s+"
    r"(\d+(?:\s*(?:,|and|-|–)\s*\d+)*)")
ANCHOR_REF = re.compile(r"((?:[\w-]+/)*[\w-]+\.md)#([\w-]+)")
#: Files that ``make bench`` / ``make reproduce`` write (git-ignored), named as outputs.
GENERATED = {"summary.md", "benchmarks/summary.md", "reports/benchmarks/summary.md",
             "reports/benchmarks/crosscheck.md"}   # written by `python -m bench crosscheck`
#: Phrases that point at notes outside the repository.
OUTSIDE = (
    re.compile(r"research note", re.I),
    re.compile(r"\bnote \d+(\.\d+)?\b"),
    re.compile(r"\(S\d{1,2}\b|[;,] S\d{1,2}\)"),
    re.compile(r"\b(signal|diagnosis|cooling_model|workbench)\.md [a-d](\.\d+)?\b"),
)


def _texts() -> list[tuple[str, str]]:
    """(file, text) for every scanned file; notebooks contribute their cell sources."""
    out = []
    paths = [PROJ_ROOT / "README.md"]
    for top in SCANNED:
        paths += sorted((PROJ_ROOT / top).rglob("*"))
    for p in paths:
        if p == HERE or not p.is_file() or ".ipynb_checkpoints" in p.parts:
            continue
        rel = str(p.relative_to(PROJ_ROOT))
        if p.suffix == ".ipynb":
            nb = json.loads(p.read_text(encoding="utf-8"))
            text = "\n".join("".join(c.get("source", "")) for c in nb["cells"])
        elif p.suffix in (".py", ".md", ".json", ".toml", ".txt", ".cfg"):
            text = p.read_text(encoding="utf-8")
        else:
            continue
        out.append((rel, text))
    return out


def _headings(md: Path) -> set[str]:
    """Numbers of the numbered headings (``## 3. Title``) and the anchors of all headings."""
    out: set[str] = set()
    for line in md.read_text(encoding="utf-8").splitlines():
        m = re.match(r"#{1,6}\s+(.*)", line)
        if not m:
            continue
        title = m.group(1).strip()
        num = re.match(r"(\d+)\.", title)
        if num:
            out.add(num.group(1))
        out.add(re.sub(r"[^\w\- ]", "", title.lower()).strip().replace(" ", "-"))
    return out


def _numbers(spec: str) -> list[str]:
    parts = re.split(r"\s*(?:,|and)\s*", spec)
    out = []
    for part in parts:
        m = re.match(r"(\d+)\s*[-–]\s*(\d+)$", part.strip())
        if m:
            out += [str(i) for i in range(int(m.group(1)), int(m.group(2)) + 1)]
        elif part.strip():
            out.append(part.strip())
    return out


def _resolve(ref: str, source: str) -> Path | None:
    for base in (PROJ_ROOT, (PROJ_ROOT / source).parent):
        p = base / ref
        if p.is_file():
            return p
    return None


TEXTS = _texts()


def test_the_scan_sees_the_whole_repository():
    files = {f for f, _ in TEXTS}
    assert "README.md" in files and "docs/architecture.md" in files
    assert any(f.startswith("notebooks/") for f in files)
    assert any(f.startswith("transcend_lab/monitor/") for f in files)


@pytest.mark.parametrize("source,text", TEXTS, ids=[f for f, _ in TEXTS])
def test_markdown_references_exist(source, text):
    missing = sorted({m.group(1) for m in MD_REF.finditer(text)
                      if _resolve(m.group(1), source) is None and m.group(1) not in GENERATED})
    assert not missing, f"{source} cites file(s) not in the repository: {missing}"


@pytest.mark.parametrize("source,text", TEXTS, ids=[f for f, _ in TEXTS])
def test_section_references_exist(source, text):
    bad = []
    for m in SECTION_REF.finditer(text):
        md = _resolve(m.group(1), source)
        if md is None:
            continue  # reported by test_markdown_references_exist
        heads = _headings(md)
        bad += [f"{m.group(1)} section {n}" for n in _numbers(m.group(2)) if n not in heads]
    for m in ANCHOR_REF.finditer(text):
        md = _resolve(m.group(1), source)
        if md is not None and m.group(2) not in _headings(md):
            bad.append(m.group(0))
    assert not bad, f"{source} cites sections that do not exist: {bad}"


@pytest.mark.parametrize("source,text", TEXTS, ids=[f for f, _ in TEXTS])
def test_no_reference_to_notes_outside_the_repository(source, text):
    hits = []
    for pattern in OUTSIDE:
        for m in pattern.finditer(text):
            line = text[:m.start()].count("\n") + 1
            hits.append(f"line {line}: {m.group(0)!r}")
    assert not hits, f"{source} refers to notes outside the repository: {hits}"


def test_the_detector_catches_dead_references():
    """The patterns above must fire on the kinds of reference this test exists for."""
    samples = ["see signal.md a.1", "(note 3.8)", "(S13)", "the research note says",
               "DESIGN.md section 7"]
    for s in samples:
        dead = [m.group(1) for m in MD_REF.finditer(s) if _resolve(m.group(1), "x") is None]
        outside = [p for p in OUTSIDE if p.search(s)]
        assert dead or outside, s
    assert _numbers("2 and 5") == ["2", "5"] and _numbers("2-4") == ["2", "3", "4"]
    assert "99" not in _headings(PROJ_ROOT / "docs" / "signals.md")


REFERENCES = PROJ_ROOT / "docs" / "cooling_model.md"


def _defined_keys() -> set[str]:
    text = REFERENCES.read_text(encoding="utf-8")
    refs = text[text.index("## 13. References"):]
    return set(re.findall(r"\*\*\[([\w-]+)\]\*\*", refs))


def test_every_constant_source_key_is_defined():
    keys = _defined_keys()
    assert len(keys) >= 10
    for f in fields(PlantParams):
        cited = re.findall(r"\[([\w-]+)\]", f.metadata["source"])
        assert set(cited) <= keys, f"PlantParams.{f.name}: undefined key(s) {set(cited) - keys}"
        kind = f.metadata["source"].split(":")[0]
        assert cited or kind in ("estimate", "tuned", "definition") or \
            f.metadata["source"].startswith("estimate"), f"PlantParams.{f.name}: no source"


def test_the_parameter_table_of_the_docs_shows_the_code_values():
    """docs/cooling_model.md section 5 is checked against PlantParams: one source of truth."""
    text = REFERENCES.read_text(encoding="utf-8")
    section = text[text.index("## 5. Parameters"):text.index("## 6.")]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = (cells[1], cells[2])
    p = PlantParams()
    assert set(rows) == {f.name for f in fields(PlantParams)}
    for f in fields(PlantParams):
        value, unit = rows[f.name]
        want = getattr(p, f.name)
        got = float("nan") if value == "NaN" else float(value)
        assert (math.isnan(want) and math.isnan(got)) or got == want, f.name
        assert unit == f.metadata["unit"], f.name
