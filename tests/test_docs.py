"""The documentation site builds with Sphinx with no warning (`make docs`: `-W`), its API page lists the public API
(`reproduction.__all__`, each with its docstring), and every gallery page shows its script's figure.

The gallery pages are made by the gallery extension (`docs/_ext/gallery.py`) from the figures of the session
fixture `gallery_run` (one `<script stem>.png` per script of `gallery/`), passed as `-D gallery_figures=...`, so that
the scripts run once per session."""

from __future__ import annotations

import html
import re
import subprocess
import sys
from pathlib import Path

import pytest

import reproduction

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
GALLERY = ROOT / "gallery"
pytestmark = pytest.mark.shares("gallery_run")  # requested by `site` while it runs: one worker's group with it


def _gallery_figures(request) -> Path:
    if not (DOCS / "_ext" / "gallery.py").is_file():
        pytest.skip("docs/_ext/gallery.py (the gallery extension) is not in this tree: index.md's toctree names "
                    "gallery/index, which it generates")
    try:
        return Path(request.getfixturevalue("gallery_run"))
    except pytest.FixtureLookupError:
        pytest.skip("the session fixture gallery_run (tests/conftest.py) is not defined: without it the build would "
                    "run every gallery script")


@pytest.fixture(scope="module")
def site(request, tmp_path_factory) -> Path:
    figures = _gallery_figures(request)
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q",
                           "-d", str(out / ".doctrees"), "-D", f"gallery_figures={figures}", str(DOCS), str(out)],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, f"the site does not build without warnings:\n{done.stderr[-4000:]}"
    return out


def test_the_api_page_lists_the_public_api(site):
    page = html.unescape((site / "api.html").read_text(encoding="utf-8"))
    documented = set(re.findall(r'id="reproduction\.([A-Za-z_]+)"', page))
    public = set(reproduction.__all__) - {"__version__"}
    assert public <= documented, f"not on the API page: {sorted(public - documented)}"
    # `run` with its parameters and its return, as help(reproduction.run) shows them
    run = page[page.index('id="reproduction.run"'):]
    for word in ("Parameters", "scene", "store", "quiet", "Returns", "Answers"):
        assert word in run[:6000], f"the API page's entry of run lacks {word!r}"


def test_every_gallery_page_shows_its_figure(site):
    scripts = sorted(GALLERY.glob("[0-9][0-9]_*.py"))
    assert scripts, "gallery/ has no script"
    for script in scripts:
        page = site / "gallery" / f"{script.stem}.html"
        assert page.is_file(), f"no gallery page for {script.name}"
        images = re.findall(r'<img[^>]+src="([^"]+)"', page.read_text(encoding="utf-8"))
        assert images, f"{page.name} shows no figure"
        for src in images:
            assert (page.parent / src).resolve().is_file(), f"{page.name}: the figure {src} is not in the site"


def test_run_says_what_it_does_its_parameters_and_its_return():
    text = reproduction.run.__doc__
    for part in ("Compute every ask", "Args:", "scene:", "store:", "quiet:", "Returns:", "None", "Raises:"):
        assert part in text, f"help(reproduction.run) lacks {part!r}"
