"""The wheel carries every subpackage: pyproject.toml names them one by one (flat layout)."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "hlpm_lammps").rglob("__init__.py")}
    assert found <= listed, f"missing from pyproject.toml [tool.setuptools] packages: {sorted(found - listed)}"


def _slug(heading):
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _sources():
    """Every file whose text, comments or docstrings may cite the repo: code (the plugin's C++ too),
    cases, the deck template, benchmarks, tests, the build files and the docs."""
    for top in ("hlpm_lammps", "cases", "templates", "benchmarks", "tests"):
        for p in (ROOT / top).rglob("*"):
            if (p.suffix in (".py", ".toml", ".lmp", ".cpp", ".h") or p.name == "CMakeLists.txt") \
                    and "data" not in p.relative_to(ROOT).parts:
                yield p
    yield from (p for p in (ROOT / "setup.py", ROOT / "pyproject.toml") if p.exists())
    yield ROOT / "README.md"
    yield from (ROOT / "docs").glob("*.md")


def test_every_cited_document_is_in_the_repo():
    """Code, cases, tests and docs cite only documents the repo has, at anchors those have."""
    anchors = {p.name: {_slug(h) for h in re.findall(r"^#+\s+(.*)$", p.read_text(), re.M)}
               for p in (ROOT / "docs").glob("*.md")}
    bad = []
    for path in _sources():
        text = path.read_text()
        bad += [f"{path.name}: {m}" for m in re.findall(r"\b(?:DESIGN|PHYSICS|CASES)\.md", text)]
        for name, anchor in re.findall(r"docs/([\w]+\.md)(?:#([\w\-]+))?", text) + (
                re.findall(r"\]\(([\w]+\.md)(?:#([\w\-]+))?\)", text) if path.parent.name == "docs" else []):
            if name not in anchors or anchor and anchor not in anchors[name]:
                bad.append(f"{path.name}: docs/{name}#{anchor}")
    assert not bad, bad


# a path from the repo's root, cited anywhere (a trailing #anchor or ::test ends it)
CITED_PATH = re.compile(r"(?<![\w./$-])((?:hlpm_lammps|benchmarks|tests|docs|cases|templates)/[\w./*<>{}$-]*)")
PLACEHOLDER = re.compile(r"[*<>{}$]|\b(?:NAME|CASE|DIR|FILE)\b")  # cases/NAME.toml, cases/*.toml, cases/<case>.toml


def test_every_cited_repo_path_exists():
    """Every repo path a docstring, comment or doc names (hlpm_lammps/..., benchmarks/..., tests/...,
    docs/..., cases/..., templates/...) is a file or folder of the repo; placeholders and globs are
    not paths, and run directories (runs/...) are generated, so neither is checked."""
    bad = []
    for path in _sources():
        for n, line in enumerate(path.read_text().splitlines(), 1):
            for cited in dict.fromkeys(CITED_PATH.findall(line)):
                cited = cited.rstrip(".")
                if not PLACEHOLDER.search(cited) and not (ROOT / cited).exists():
                    bad.append(f"{path.relative_to(ROOT)}:{n}: {cited}")
    assert not bad, bad
