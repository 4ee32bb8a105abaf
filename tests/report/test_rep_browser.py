"""The page in a real browser: headless Chromium renders the summary and decodes every image."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import rep_synth

from bench.report.html import INDEX_HTML

BROWSER = shutil.which("chromium") or (
    "/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None
)
pytestmark = pytest.mark.skipif(
    BROWSER is None, reason="no chromium here (Debian: apt-get install chromium)"
)
TIMEOUT_S = 60


def _chromium(profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    assert BROWSER is not None
    cmd = [
        BROWSER,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        *args,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)


def test_the_page_renders_its_summary_and_images(tmp_path: Path) -> None:
    d, _ = rep_synth.report_dir(tmp_path / "report", video="failed")
    url = (d / INDEX_HTML).resolve().as_uri()
    shot = tmp_path / "shot.png"
    run = _chromium(tmp_path / "profile", f"--screenshot={shot}", "--window-size=1280,2000", url)
    assert shot.is_file(), run.stderr[-2000:]
    img = iio.imread(shot)
    assert img.shape[:2] == (2000, 1280)
    grey = img[..., :3].astype(np.float64).mean(axis=2)
    assert grey.std() > 20  # not a blank page
    assert (grey < 100).mean() > 0.005  # text and figures drawn
    dom = _chromium(tmp_path / "profile", "--virtual-time-budget=10000", "--dump-dom", url).stdout
    m = re.search(r'id="images-loaded" data-loaded="(\d+)" data-total="(\d+)"', dom)
    assert m, dom[:2000]
    loaded, total = int(m.group(1)), int(m.group(2))
    assert total >= 3 and loaded == total  # two plots and the replay GIF decoded
    summary = dom[dom.index('<table class="summary">') :]
    summary = summary[: summary.index("</table>")]
    assert "evil&lt;script&gt;" in summary and ">FAIL<" in summary and ">1/2<" in summary
