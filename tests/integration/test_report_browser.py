"""The HTML report rendered in headless Chromium: every figure decoded, key numbers shown.

Needs Debian's ``chromium`` (``apt-get install -y chromium``); skipped with that reason when
it is absent. Two pages: one from a real ``hislo run`` of the default scenario (when every
stage is installed) and one rendered from a rendering-test case (real force, ISO and
optimiser stages, a synthetic seat record), so the template is checked in a browser
whatever stage is missing.
"""

import re
import shutil
import subprocess
from html import escape as html_escape
from pathlib import Path

import pytest

from hislo.job.run import report_html
from hislo.study.case import stage_status
from hislo.reporting.report import FIGURES, make_figures

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium is not installed (Debian: apt-get install -y "
    "chromium); the report page is then only checked as text")

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


def _chromium(tmp_path: Path, *args: str) -> str:
    profile = tmp_path / "chromium-profile"
    profile.mkdir(exist_ok=True)
    done = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def _check_page(page: Path, tmp_path: Path, summary: dict) -> None:
    dom = _chromium(tmp_path, "--dump-dom", page.as_uri())
    # the page's own script counted the images the browser decoded (naturalWidth > 0)
    ok = re.search(r'data-figures-ok="(\d+)"', dom)
    assert ok and int(ok.group(1)) == len(FIGURES), "not every figure was decoded"
    assert f"{len(FIGURES)} of {len(FIGURES)}" in dom
    assert f'{summary["impact"]["peak_dynamic_force_kN"]:.4g} kN' in dom
    assert f'{summary["exposure"]["a8_m_s2"]:.3g} m/s²' in dom
    assert f'{summary["exposure"]["vdv8_m_s1_75"]:.3g}' in dom
    assert summary["exposure"]["health_zone"] in dom
    # the DOM serialiser escapes & < > in text ("crest factor 12.7 (z) > 9")
    assert html_escape(summary["exposure"]["governing_reason"], quote=False) in dom
    assert f'{summary["recommendation"]["dump_height_m"]:.3g} m' in dom
    shot = tmp_path / "page.png"
    _chromium(tmp_path, "--window-size=1280,2400", f"--screenshot={shot}", page.as_uri())
    import matplotlib.image as mpimg

    img = mpimg.imread(shot)
    assert img.shape[0] >= 2000 and img.shape[1] == 1280
    assert img[..., :3].std() > 0.05  # not a blank page


def test_rendered_report_in_browser(tmp_path):
    from report_case import build_report_case

    case, comparison, no_cushion, opt, tables, summary = build_report_case()
    html = report_html(case, opt, tables, summary,
                       make_figures(case, comparison, opt, no_cushion))
    page = tmp_path / "report.html"
    page.write_text(html, encoding="utf-8")
    _check_page(page, tmp_path, summary)


@pytest.mark.skipif(any(stage_status().values()),
                    reason="a stage of the main job is not installed: "
                    + "; ".join(v for v in stage_status().values() if v))
def test_hislo_run_report_in_browser(tmp_path):
    import json

    from hislo.cli import main

    out = tmp_path / "run"
    # 500 Hz (a quarter of the default): the page and its figures are what is checked,
    # and a quarter of the samples keeps the run short
    main(["run", "--out", str(out), "--impact", "momentum-flux", "--n-heights", "2",
          "--sub-passes", "0,1", "--sample-rate-hz", "500"])
    summary = json.loads((out / "summary.json").read_text())
    _check_page(out / "report.html", tmp_path, summary)
