"""docs/model.md and its figures stay in step with the code and with each other.

- The committed figures (docs/img/*.svg) are what scripts/draw_model_figures.py draws from
  the current link model, byte for byte: a change of the model that moves a joint, a
  polygon or a muscle shows up here until the figures are redrawn
  (``python scripts/draw_model_figures.py``).
- Every figure is well-formed SVG with a title and real text labels, and the document
  embeds every figure (and no missing one).
- Every "docs/model.md §N" cited anywhere in the repository names a section that exists.
- The project never points at the specification it was built from: no file names the
  upstream spec file or the shared directory beside the checkout.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "model.md"
IMG = ROOT / "docs" / "img"
SCRIPT = ROOT / "scripts" / "draw_model_figures.py"
SVG_NS = "{http://www.w3.org/2000/svg}"

# Directories that are not the project's files (tooling state, caches, the smoke rootfs).
SKIP_DIRS = {
    ".git", ".venv", "__pycache__", ".pytest_cache", ".hypothesis", ".mypy_cache",
    ".ruff_cache", ".smoke", "node_modules", "build", "dist",
}  # fmt: skip


@cache
def figures_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("draw_model_figures", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@cache
def drawn() -> dict[str, str]:
    rendered: dict[str, str] = figures_module().render_all()
    return rendered


def committed_svgs() -> list[Path]:
    return sorted(IMG.glob("*.svg"))


def project_files() -> list[Path]:
    """The repository's files: git's tracked and untracked-but-not-ignored files, or a walk
    that skips tooling directories where there is no git checkout."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-co", "--exclude-standard", "-z"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        ).stdout
        paths = [ROOT / p for p in out.decode("utf-8").split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        paths = []
        for dirpath, dirnames, filenames in os.walk(ROOT):
            dirnames[:] = [
                d for d in dirnames if d not in SKIP_DIRS and not d.endswith(".egg-info")
            ]
            paths += [Path(dirpath) / f for f in filenames]
    return sorted(
        p for p in paths if p.is_file() and not (set(p.relative_to(ROOT).parts) & SKIP_DIRS)
    )


# --- (a) the figures are the model's ---------------------------------------------------------
def test_the_script_draws_a_known_set_of_figures() -> None:
    names = set(drawn())
    assert names == {p.name for p in committed_svgs()}, (
        "redraw: python scripts/draw_model_figures.py"
    )
    assert len(names) >= 9


@pytest.mark.parametrize("name", sorted(figures_module().FIGURES))
def test_committed_figure_is_what_the_model_draws_now(name: str) -> None:
    path = IMG / f"{name}.svg"
    assert path.exists(), f"{path} is missing: python scripts/draw_model_figures.py"
    assert path.read_bytes() == drawn()[f"{name}.svg"].encode("utf-8"), (
        f"{path.name} is out of date with the model: python scripts/draw_model_figures.py"
    )


def test_drawing_is_deterministic() -> None:
    first = figures_module().render_all()
    second = figures_module().render_all()
    assert first == second


# --- (b) well-formed figures with titles and labels -------------------------------------------
UNIT = re.compile(r"\d\s?(°|m\b|N\b|cm²|N·m)")


@pytest.mark.parametrize("path", committed_svgs(), ids=lambda p: p.name)
def test_figure_is_svg_with_a_title_and_labelled_units(path: Path) -> None:
    root = ET.fromstring(path.read_bytes())
    assert root.tag == f"{SVG_NS}svg"
    title = root.find(f"{SVG_NS}title")
    assert title is not None and (title.text or "").strip()
    texts = ["".join(t.itertext()) for t in root.iter(f"{SVG_NS}text")]
    assert texts, "no <text> labels"
    assert any(UNIT.search(t) for t in texts), "no label carries a unit"


def test_the_document_embeds_every_figure_and_only_existing_ones() -> None:
    doc = DOC.read_text(encoding="utf-8")
    linked = set(re.findall(r"\]\(img/([^)\s]+\.svg)\)", doc))
    assert linked == {p.name for p in committed_svgs()}


# --- (c) section references resolve ------------------------------------------------------------
REFERENCE = re.compile(r"docs/model\.md\s*§\s*(\d+)")
HEADING = re.compile(r"^#{2,3} (\d+)\. ", re.MULTILINE)


def test_the_document_has_its_sections_in_order() -> None:
    # 1..17, then 19 (fatigue); 18 (predicted motion) is written on another branch
    numbers = [int(n) for n in HEADING.findall(DOC.read_text(encoding="utf-8"))]
    assert numbers == list(range(1, len(numbers) + 1)) and len(numbers) >= 19


def test_every_section_reference_points_to_a_heading() -> None:
    sections = set(HEADING.findall(DOC.read_text(encoding="utf-8")))
    dangling = []
    seen = 0
    for path in project_files():
        if path.suffix not in {".py", ".json", ".md"}:
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        for number in REFERENCE.findall(text):
            seen += 1
            if number not in sections:
                dangling.append(f"{path.relative_to(ROOT)}: §{number}")
    assert seen > 0  # the figure script cites the document, at least
    assert not dangling, dangling


# --- (d) no pointer to the upstream specification ---------------------------------------------
# (built from parts, so that this file does not contain what it looks for)
FORBIDDEN = ("MODEL" + ".md", ".." + "/shared")


def test_no_file_points_at_the_upstream_spec() -> None:
    offending = []
    for path in project_files():
        data = path.read_bytes()
        for needle in FORBIDDEN:
            if needle.encode("utf-8") in data:
                offending.append(f"{path.relative_to(ROOT)}: {needle}")
    assert not offending, f"{len(offending)} occurrences, e.g. {offending[:10]}"


def test_the_readme_lists_every_benchmark() -> None:
    """Each runnable module of bench/ (one with a ``__main__`` block) has its line in the
    README's Benchmarks section, and every line there names one that exists."""
    runnable = {
        p.stem
        for p in (ROOT / "bench").glob("*.py")
        if 'if __name__ == "__main__":' in p.read_text(encoding="utf-8")
    }
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Benchmarks", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"python -m bench\.(\w+)", section))
    assert runnable and listed == runnable
