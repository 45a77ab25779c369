"""eventplan.report.page: the report page in a real headless browser (Chromium).

The page is rendered from a synthetic summary (``test_report_summary.synthetic_job``), loaded
by Debian's ``chromium-headless-shell`` (``make test`` installs it), and its DOM dumped after
the load event: the page's own script has recorded each image's decoded width and any
script error there; the browser's console (``--enable-logging=stderr``) must stay silent.
Chromium missing fails these tests; it never skips them.
"""

from __future__ import annotations

import base64
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from eventplan.report.figures import all_figures
from eventplan.report.page import FIGURE_SECTIONS, PAGE_SECTIONS, render_page, write_report
from eventplan.report.summary import build_summary
from tests.eventplan.test_report_summary import synthetic_job

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser")


def browser() -> str:
    """The headless Chromium; fails the test when there is none."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("no headless Chromium (chromium-headless-shell): `make test` installs it as "
                "root, or: sudo apt-get install -y chromium-headless-shell", pytrace=False)


def load_page(page: Path, timeout_s: float = 120.0) -> tuple[str, list[str]]:
    """(the DOM after the load event, the browser's console lines) of a local page."""
    result = subprocess.run(
        [browser(), "--headless", "--disable-gpu", "--no-sandbox", "--enable-logging=stderr",
         "--v=0", "--virtual-time-budget=5000", "--dump-dom", page.resolve().as_uri()],
        capture_output=True, text=True, timeout=timeout_s, check=False)
    assert result.returncode == 0, result.stderr[-2000:]
    console = [line for line in result.stderr.splitlines() if ":CONSOLE" in line]
    return result.stdout, console


def assert_page_is_whole(dom: str, console: list[str], figures: list[str]) -> None:
    """No console message or script error, every section, every image decoded."""
    assert console == [], console
    body = re.search(r"<body([^>]*)>", dom)
    assert body is not None, dom[:500]
    attributes = body.group(1)
    assert 'data-loaded="yes"' in attributes, attributes
    assert "data-errors" not in attributes, attributes
    for section in PAGE_SECTIONS:
        assert f'<section id="{section}" data-section="{section}">' in dom, section
    widths = dict(re.findall(r'<img id="fig-([a-z]+)"[^>]*data-natural-width="(\d+)"', dom))
    assert sorted(widths) == sorted(figures), widths
    assert all(int(w) > 100 for w in widths.values()), widths
    images = len(re.findall(r"<img ", dom))
    assert f'data-images="{images}/{images}"' in attributes, attributes


EVERY_FIGURE = sorted(name for figures in FIGURE_SECTIONS.values() for name, _ in figures)


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("report")
    write_report(build_summary(synthetic_job()), folder)
    return folder


def test_the_page_loads_whole_in_a_headless_browser(report):
    dom, console = load_page(report / "index.html")
    assert_page_is_whole(dom, console, EVERY_FIGURE)
    assert "every check passed" in dom


def test_the_page_is_self_contained(report):
    html = (report / "index.html").read_text()
    assert "<link" not in html
    assert not re.search(r'(src|href)="(?!data:image/png;base64,|#)', html)
    assert "url(" not in html and "@import" not in html


def test_the_page_is_rendered_from_summary_json(report):
    import json

    summary = json.loads((report / "summary.json").read_text())
    assert (report / "index.html").read_text() == render_page(summary)
    for check in summary["checks"]:
        assert check["name"].replace("'", "&#x27;").replace(">", "&gt;") in \
            (report / "index.html").read_text()


def test_a_failed_check_shows_on_the_page(tmp_path):
    job = synthetic_job()
    job["certificates"]["motions"][0]["stable"] = False
    _, page = write_report(build_summary(job), tmp_path)
    html = page.read_text()
    assert "1 check(s) FAILED" in html and 'data-passed="no"' in html
    assert '<td class="fail">FAIL</td>' in html


def test_the_browser_check_sees_a_broken_image_and_a_script_error(tmp_path):
    """The checks above can fail: a PNG that does not decode and a script that throws."""
    summary = build_summary(synthetic_job())
    figures = all_figures(summary["job"])
    figures["region"] = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAA")  # a truncated PNG
    page = tmp_path / "index.html"
    page.write_text(render_page(summary, figures).replace(
        "</body>", "<script>notDefined();</script></body>"))
    dom, console = load_page(page)
    with pytest.raises(AssertionError):
        assert_page_is_whole(dom, console, EVERY_FIGURE)
    assert re.search(r'<img id="fig-region"[^>]*data-natural-width="0"', dom)
    assert any("notDefined" in line for line in console)
    assert "data-errors" in re.search(r"<body([^>]*)>", dom).group(1)


def test_a_job_without_runs_still_renders_every_section(tmp_path):
    job = synthetic_job()
    job["runs"] = []
    _, page = write_report(build_summary(job), tmp_path)
    dom, console = load_page(page)
    assert_page_is_whole(dom, console, ["graph", "profile", "region"])
    assert 'No data for the figure "progress"' in dom


def test_the_gains_table_shows_a_held_motions_payload_start_range():
    job = synthetic_job()
    motion = job["certificates"]["motions"][0]
    held = {**motion, "transition": "t5", "holding": True,
            "payload_start": {"low": -1.0, "high": 0.15211, "drive_m_s2": 0.2,
                              "slope_m_s2": -1.31}}
    up = {**motion, "transition": "t3", "holding": True,
          "payload_start": {"low": -1.0, "high": "inf", "drive_m_s2": 0.2, "slope_m_s2": 0.13}}
    job["certificates"]["motions"] = [motion, held, up]
    html = render_page(build_summary(job))
    assert "starts with payload mass error" in html
    assert "(-100.0 %, +15.2 %)" in html and "(-100.0 %, inf)" in html
