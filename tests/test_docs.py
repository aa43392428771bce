"""The documentation: no link leaves the repository, every relative link
and anchor resolves, nothing speaks of how the project is developed, the
Python examples in docs/ run, and the API reference builds in strict mode
(a broken reference, an unknown module or a missing page fails it)."""

from pathlib import Path
import re
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md",
         *sorted((ROOT / "docs").rglob("*.md")),
         *sorted((ROOT / "examples").glob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
URL = re.compile(r"\b[a-z][a-z0-9+.-]*://[^\s)`'\"]+", re.I)
# addresses on the user's own machine (Meshcat, a Dask scheduler) only
LOCAL = re.compile(r"^(https?|tcp)://(localhost|127\.0\.0\.1|HOST)\b")
DEVELOPMENT = re.compile(
    r"\bissue #?\d+|\bsession \d+|\bsessions?\b|development machine|"
    r"\.\./shared\b", re.I)


def slug(heading: str) -> str:
    """The anchor a heading gets (GitHub's and MkDocs' toc rule for
    plain words)."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    text = page.read_text()
    return {slug(h) for h in re.findall(r"^#+ (.+)$", text, flags=re.M)}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_no_link_leaves_the_repository(page: Path):
    text = page.read_text()
    outside = [u for u in URL.findall(text) if not LOCAL.match(u)]
    assert not outside, f"{page.name} links outside the repository: {outside}"
    for target in LINK.findall(text):
        path, _, anchor = target.partition("#")
        resolved = (page.parent / path) if path else page
        assert resolved.exists(), f"{page.name}: {target} does not exist"
        assert ROOT in resolved.resolve().parents or \
            resolved.resolve() == ROOT, f"{page.name}: {target} is outside"
        if anchor and resolved.suffix == ".md":
            assert anchor in anchors(resolved), \
                f"{page.name}: no heading for #{anchor} in {resolved.name}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_no_words_about_development(page: Path):
    found = DEVELOPMENT.findall(page.read_text())
    assert not found, f"{page.name} speaks of development: {found}"


def test_no_link_checker_misses_an_outside_link():
    assert URL.findall("see https://example.org/x.") == \
        ["https://example.org/x."]
    assert not LOCAL.match("https://example.org")
    assert LOCAL.match("http://localhost:7000")
    assert DEVELOPMENT.findall("as issue 8 said")


@pytest.mark.parametrize(
    "page", [p for p in PAGES if "```python" in p.read_text()
             and p.name != "README.md"], ids=lambda p: p.name)
def test_docs_examples_run(page: Path):
    for block in re.findall(r"```python\n(.*?)```", page.read_text(),
                            flags=re.S):
        exec(compile(block, str(page.relative_to(ROOT)), "exec"), {})


def test_api_reference_builds_strict(tmp_path: Path):
    mkdocs = shutil.which("mkdocs", path=str(Path(sys.executable).parent))
    assert mkdocs, "mkdocs is a test dependency (pyproject's docs extra)"
    done = subprocess.run(
        [mkdocs, "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    page = (tmp_path / "site" / "api" / "controllers" / "index.html")
    html = page.read_text()
    # the reference holds the docstrings, not only the headings
    assert "design_dynamic" in html and "filter_mu" in html


def test_the_readmes_count_of_fault_cases_is_the_tests():
    text = (ROOT / "README.md").read_text()
    claimed = int(re.search(r"The tests check (\d+) fault\s+cases", text)
                  .group(1))
    command = re.search(r"`python -m pytest --collect-only -q ([^`]+)`",
                         text.replace("\n", " ")).group(1).split()
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", *command],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    found = int(re.search(r"(\d+) tests? collected", done.stdout).group(1))
    assert claimed == found, f"README says {claimed}, the tests hold {found}"
