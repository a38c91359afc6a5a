"""The project's face: one version (pyproject.toml's) in the package, the command line and CITATION.cff; the MIT
licence; and the citation of the paper as its LaTeX source gives it (title and authors, nothing it does not state)."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper" / "paper.tex"


@pytest.fixture(scope="module")
def version():
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["project"]["version"]


@pytest.fixture(scope="module")
def citation():
    return yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


def test_the_citation_names_the_software_at_pyproject_version_under_mit(citation, version):
    assert citation["cff-version"] == "1.2.0"
    assert citation["type"] == "software"
    assert str(citation["version"]) == version
    assert citation["license"] == "MIT"
    assert citation["title"].startswith("reproduction: ")
    assert citation["authors"], "a CITATION.cff needs its authors"


def test_the_licence_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License")
    assert "Copyright (c) 2026 the reproduction authors" in text
    assert "THE SOFTWARE IS PROVIDED \"AS IS\"" in text


def test_the_preferred_citation_is_the_paper_as_its_source_gives_it(citation):
    """Title and authors (given and family names, in order) as in paper.tex; no journal, year or DOI, which the
    source does not state."""
    paper = citation["preferred-citation"]
    assert paper["type"] == "article"
    assert not {"doi", "journal", "year", "volume", "pages", "issue"} & set(paper)
    names = [(a["given-names"], a["family-names"]) for a in paper["authors"]]
    assert [family for _, family in names] == ["Su", "Riccobelli", "Chen", "Chen", "Ciarletta"]
    if not PAPER.exists():
        pytest.skip(f"the paper's source is not at {PAPER}")
    tex = PAPER.read_text(encoding="utf-8")
    assert paper["title"] == re.search(r"\\title\{([^}]*)\}", tex).group(1)
    # the names before the first affiliation, their superscripts ($^{1,\,*}$) and line breaks taken out
    authors = re.search(r"\\author\{(.*?)\$\^\{1\}\$ ", tex, re.S).group(1)
    tex_names = [n.strip() for n in re.sub(r"\$.*?\$|\\\\", "", authors).split(",") if n.strip()]
    assert [f"{given} {family}" for given, family in names] == tex_names


def test_the_package_and_the_command_line_say_the_version(version):
    import reproduction

    assert reproduction.__version__ == version
    done = subprocess.run([sys.executable, "-m", "reproduction", "--version"], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"reproduction {version}"


def test_without_installed_metadata_the_version_comes_from_pyproject(monkeypatch, version):
    """A source tree on the path but not installed: `_version` reads pyproject.toml."""
    from importlib import metadata

    from reproduction import version as module

    def not_installed(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "version", not_installed)
    assert module._version() == version
