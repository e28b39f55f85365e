"""report.html: self-contained, loads in headless Chromium without a console error, and
renders a page that is not blank."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from enginemount.cli import main

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "t2"
    assert main(["run", str(PROBLEMS / "table2-example2.yaml"), "--out", str(out)]) == 0
    return out


def test_report_is_self_contained(results):
    page = (results / "report.html").read_text()
    summary = json.loads((results / "summary.json").read_text())
    assert page.startswith("<!DOCTYPE html>")
    # no external resource of any kind: every src is inline data
    assert not re.search(r"(src|href)\s*=\s*['\"](?!data:)", page)
    assert "<script" not in page
    assert page.count("data:image/png;base64,") == 1            # multipliers.png
    assert summary["name"] in page and "formulation" in page.lower()
    assert "multipliers.csv" in page and "Warnings" in page and "Accuracy" in page
    assert f"{summary['instability_factor']:.7f}" in page      # the verdict line


@pytest.mark.skipif(BROWSER is None, reason="no chromium on this machine (Debian package "
                                            "'chromium'; .ci/run installs it)")
def test_report_renders_in_headless_chromium(results, tmp_path):
    shot = tmp_path / "shot.png"
    profile = tmp_path / "profile"
    r = subprocess.run([BROWSER, "--headless", "--no-sandbox", "--disable-gpu",
                        "--disable-quic", "--no-first-run", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
                        "--window-size=1200,1600", f"--screenshot={shot}",
                        (results / "report.html").as_uri()],
                       capture_output=True, text=True, timeout=120)
    assert shot.exists(), r.stderr[-2000:]
    console = [line for line in r.stderr.splitlines() if "CONSOLE" in line]
    assert not console, console
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert np.std(img[..., :3]) > 0.05            # not a blank page
