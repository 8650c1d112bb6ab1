"""report/index.html: one self-contained page with every table, figure, exclusion and version."""

from __future__ import annotations

import html
import re
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from quadshake_cli.analysis import figures
from quadshake_cli.analysis.html_report import report_html, write_html_report
from quadshake_cli.analysis.report import study_tables

VOID = {"meta", "img", "br", "hr", "link", "input"}


class _Checker(HTMLParser):
    """Tags balanced; every src / href local (data: URIs or in-page anchors)."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.sources: list[str] = []
        self.tags: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.sources += [v for k, v in attrs if k in ("src", "href")]
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (self.stack[-3:], tag)
        self.stack.pop()


@pytest.fixture
def page(study, tmp_path):
    handshakes, subjects = study
    figures.satisfaction_bars(subjects, tmp_path / "satisfaction.png")
    figures.optimum_scatter(subjects, tmp_path / "optimum.png")
    tables = study_tables(handshakes, subjects)
    path = write_html_report(
        tmp_path,
        tables=tables,
        left_out={"09": "pilot session (use --include-pilot)"},
        warnings=["bad/session.yaml: not valid YAML <here>"],
        protocols=[{"name": "chappuis2024", "description": "The paper's protocol.",
                    "sha256": "ab" * 32, "subjects": ["01", "02", "03", "04"]}],
        n_subjects=4,
        n_handshakes=len(handshakes),
        version="9.9.9",
    )  # fmt: skip
    return path, tables


def test_the_page_holds_every_table_cell_figure_exclusion_and_the_version(page):
    path, tables = page
    assert path.name == "index.html"
    text = path.read_text(encoding="utf-8")
    checker = _Checker()
    checker.feed(text)
    assert checker.stack == []  # well formed
    assert all(src.startswith(("data:image/png;base64,", "#")) for src in checker.sources)
    assert "script" not in checker.tags and "link" not in checker.tags  # nothing to fetch
    assert checker.tags.count("img") == 2
    for table in tables:
        assert f"<caption>{html.escape(table.title)}</caption>" in text
        for row in table.rows:
            for cell in row:
                assert f"<td>{html.escape(cell)}</td>" in text
    assert "left out: 09 (pilot session (use --include-pilot))" in text
    assert "not valid YAML &lt;here&gt;" in text  # escaped, not markup
    assert "quadshake 9.9.9" in text and "chappuis2024" in text and "abababababab" in text


def test_figures_are_embedded_byte_for_byte(page, tmp_path):
    import base64

    path, _ = page
    text = path.read_text(encoding="utf-8")
    embedded = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert base64.b64decode(embedded[0]) == (tmp_path / "optimum.png").read_bytes()


def test_without_figures_or_protocols_the_page_says_so(study, tmp_path):
    handshakes, subjects = study
    text = report_html(
        [], tmp_path, left_out={}, warnings=[], protocols=[], n_subjects=0, n_handshakes=0,
        version="1",
    )  # fmt: skip
    assert "No session was left out" in text and "No protocol snapshot" in text
    assert "<img" not in text


def _browser() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.mark.skipif(_browser() is None, reason="no headless browser (chromium) installed")
def test_a_headless_browser_renders_the_page_with_its_figures(page, tmp_path):
    import matplotlib.image as mpimg

    path, _ = page
    shot = tmp_path / "shot.png"
    subprocess.run(
        [_browser(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         f"--screenshot={shot}", "--window-size=1200,8000", path.resolve().as_uri()],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    img = mpimg.imread(shot)[..., :3]
    assert img.shape[:2] == (8000, 1200)
    assert np.std(img) > 0.05  # text, tables and figures, not a blank or error page
    colourful = np.abs(img[..., 0] - img[..., 2]) > 0.25  # the figures' blue / orange points
    assert colourful.sum() > 200
