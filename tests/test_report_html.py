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
    assert main(["run", str(PROBLEMS / "paper-engine-study.yaml"), "--only", "table2-example2",
                 "--out", str(out)]) == 0
    return out / "table2-example2"            # the analysis' folder: its own report.html


def test_report_is_self_contained(results):
    page = (results / "report.html").read_text()
    summary = json.loads((results / "summary.json").read_text())
    assert page.startswith("<!DOCTYPE html>")
    # no external resource of any kind: every src is inline data
    assert not re.search(r"(src|href)\s*=\s*['\"](?!data:|#)", page)     # in-page anchors only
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


# --- the report an engineer hands on (issue 24 item 2) ---------------------------------

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]
#: Chromium's own background services, which it calls whatever the page (seen in its
#: net log with these flags on a blank page too); any other host is the page's.
BROWSER_HOSTS = ("google.com", "googleapis.com", "gvt1.com")


@pytest.fixture(scope="module")
def engine_report(tmp_path_factory):
    """A swept response in rpm of the inline-4 with two load cases and a travel limit."""
    import yaml

    from fixtures import inline4

    d = inline4()
    d["name"] = "i4-report"
    d["mounts"][1]["travel"] = {"z": "3 mm", "x": "1 mm"}
    d["load_cases"] = [{"name": "full load", "drive_torque_Nm": 300},
                       {"name": "braking", "acceleration_g": [-0.8, 0, 0]}]
    d["analysis"] = {"kind": "response", "intervals": 16, "orders": 8,
                     "speeds_hz": {"start": "600 rpm", "stop": "3000 rpm", "step": "600 rpm"}}
    root = tmp_path_factory.mktemp("e")
    f = root / "p.yaml"
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    assert main(["run", str(f), "--out", str(root / "out")]) == 0
    return root / "out"


def _chromium(page: Path, tmp: Path, *extra) -> subprocess.CompletedProcess:
    return subprocess.run([BROWSER, *CHROMIUM_FLAGS, f"--user-data-dir={tmp / 'profile'}",
                           *extra, page.as_uri()], capture_output=True, text=True,
                          timeout=120)


def _requests(net_log: Path) -> set[str]:
    """Hosts of the URL requests in Chromium's net log, less its own services."""
    urls = re.findall(r'"url":"([a-z]+://[^"/]*)', net_log.read_text())
    return {u for u in urls if not any(u.endswith(h) or f".{h}" in u
                                       for h in BROWSER_HOSTS)}


class _Tables:
    """The rendered page's tables: caption -> rows of cell texts."""

    def __init__(self, dom: str):
        from html.parser import HTMLParser

        self.tables: dict = {}
        out = self

        class P(HTMLParser):
            caption, rows, cell, where = None, None, None, None

            def handle_starttag(self, tag, attrs):
                if tag == "table":
                    self.rows = []
                elif tag == "caption":
                    self.where = "caption"
                    self.caption = ""
                elif tag == "tr" and self.rows is not None:
                    self.rows.append([])
                elif tag in ("td", "th") and self.rows is not None:
                    self.where, self.cell = "cell", ""

            def handle_endtag(self, tag):
                if tag in ("td", "th") and self.rows is not None and self.where == "cell":
                    self.rows[-1].append(self.cell)
                    self.where = None
                elif tag == "caption":
                    self.where = None
                elif tag == "table" and self.rows is not None:
                    out.tables[self.caption or f"table {len(out.tables)}"] = self.rows
                    self.rows, self.caption = None, None

            def handle_data(self, data):
                if self.where == "caption":
                    self.caption += data
                elif self.where == "cell":
                    self.cell += data

        P().feed(dom)


@pytest.mark.skipif(BROWSER is None, reason="no chromium on this machine (Debian package "
                                            "'chromium'; .ci/run installs it)")
def test_the_engineers_report_in_headless_chromium(engine_report, tmp_path):
    """The page loads with no request of its own (Chromium's net log: only its own
    background services; a control page with one external image is caught), its
    rendered tables hold the summary's numbers (the static loads per load case and the
    dynamic RMS and peak per mount), and its screenshot is not blank."""
    page = engine_report / "report.html"
    summary = json.loads((engine_report / "summary.json").read_text())
    net = tmp_path / "net.json"
    r = _chromium(page, tmp_path, f"--log-net-log={net}", "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    assert _requests(net) == set()
    control = tmp_path / "control.html"
    control.write_text("<!DOCTYPE html><html><body><img src='http://127.0.0.1:9/x.png'>"
                       "</body></html>")
    net2 = tmp_path / "net2.json"
    _chromium(control, tmp_path, f"--log-net-log={net2}", "--dump-dom")
    assert _requests(net2) == {"http://127.0.0.1:9"}          # the check sees a request

    tables = _Tables(r.stdout).tables
    static = tables["static force and deflection per mount and load case"]
    loads = summary["mount_loads"]
    assert [row[1] for row in static[1:4]] == ["gravity", "full load", "braking"]
    for m in range(4):
        for c, case in enumerate(loads["load_cases"]):
            row = static[1 + 3 * m + c]
            assert row[0] == f"mounts[{m}]" and row[1] == case["name"]
            np.testing.assert_allclose([float(x) for x in row[2:5]], case["force_N"][m],
                                       rtol=5e-4, atol=5e-4)
            np.testing.assert_allclose([float(x) for x in row[5:8]],
                                       1e3 * np.array(case["deflection_m"][m]), rtol=5e-3,
                                       atol=5e-6)
    assert static[4][8] == "x: -1 to 1, z: -3 to 3"            # mounts[1]'s travel, mm
    dynamic = tables["dynamic RMS and peak force per mount and axis"]
    detail = next(x for x in summary["per_speed"]
                  if x["speed_hz"] == summary["detail_speed_hz"])
    for m in range(4):
        np.testing.assert_allclose([float(x) for x in dynamic[1 + m][1:7]],
                                   detail["mount_force_rms_N"][m]
                                   + detail["mount_force_peak_N"][m], rtol=5e-4, atol=1e-9)
        assert dynamic[1 + m][7].startswith("order 2: ")
    text = r.stdout
    assert "at 600 rpm, the speed of the largest total force RMS" in text
    assert "goes into tension in load case 'full load'" in text     # warnings, plain words
    assert "orders_by_speed_db.png" in text

    shot = tmp_path / "shot.png"
    _chromium(page, tmp_path, "--window-size=1200,1600", f"--screenshot={shot}")
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[0] > 100 and np.std(img[..., :3]) > 0.05        # not a blank page


def test_a_page_of_several_sections_navigates_between_them():
    """What a study will hand to render_page: one section per analysis, a link to each."""
    from enginemount.report.html import render_page, render_section

    a = render_section({"name": "a", "kind": "modes"}, ["ok"], [], {}, {}, "a")
    b = render_section({"name": "b", "kind": "static"}, ["ok"], ["careful"], {}, {}, "b")
    page = render_page("engine", [("a", "a (modes)", a), ("b", "b (static)", b)])
    assert page.count("<section id=") == 2
    assert "<nav><a href='#a'>a (modes)</a><a href='#b'>b (static)</a></nav>" in page
    assert "No warnings." in page and "Warnings (1)" in page and "careful" in page


def test_the_optimisation_table_marks_active_bounds_and_constraints():
    """From the bundled optimisation's summary.json: one row per design variable, the
    bounds an optimum sits on (within 1e-6 of the range) marked, and the verified
    constraints with the stability limit active (j within 1e-4 of rho_max)."""
    from enginemount.report.sections import kind_tables

    root = Path(__file__).resolve().parents[1]
    s = json.loads((root / "results" / "inline4-optimize" / "summary.json").read_text())
    tables = _Tables(kind_tables(s)).tables
    rows = tables["design variables"][1:]
    assert len(rows) == len(s["design"])
    for row, d in zip(rows, s["design"], strict=True):
        span = 1e-6 * (d["upper"] - d["lower"])
        want = ("lower bound" if d["final"] - d["lower"] <= span else "upper bound"
                if d["upper"] - d["final"] <= span else "")
        assert row[0] == d["parameter"] and row[6] == want
        assert float(row[5]) == pytest.approx(d["final"], rel=1e-5)
    assert any(r[6] for r in rows) and not all(r[6] for r in rows)
    stab = tables["constraints at the optimum (verified)"][1]
    j = s["verification"]["max_instability_factor"]
    assert stab[3] == ("active" if j >= (1 - 1e-4) * s["rho_max"] else "")


@pytest.fixture(scope="module")
def study_report(tmp_path_factory):
    """The bundled inline-4 study cut to three cheap analyses (modes, static, balance)."""
    import yaml

    d = yaml.safe_load((PROBLEMS / "inline4-study.yaml").read_text())
    d["analyses"] = [a for a in d["analyses"] if a["name"] in ("modes", "static", "balance")]
    root = tmp_path_factory.mktemp("s")
    f = root / "study.yaml"
    f.write_text(yaml.safe_dump(d, sort_keys=False))
    assert main(["run", str(f), "--out", str(root / "out")]) == 0
    return root / "out"


@pytest.mark.skipif(BROWSER is None, reason="no chromium on this machine (Debian package "
                                            "'chromium'; .ci/run installs it)")
def test_a_study_report_in_headless_chromium(study_report, tmp_path):
    """The study's one page loads with no request of its own, its overview table lists
    the study summary's analyses with their verdicts, every analysis has its section and
    a link to it, the free-force table holds the balance summary's numbers, and its
    screenshot is not blank."""
    page = study_report / "report.html"
    top = json.loads((study_report / "summary.json").read_text())
    net = tmp_path / "net.json"
    r = _chromium(page, tmp_path, f"--log-net-log={net}", "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    assert _requests(net) == set()
    tables = _Tables(r.stdout).tables
    overview = tables["the analyses of the study and their verdicts"]
    assert [row[:3] for row in overview[1:]] == [[e["name"], e["kind"], e["verdict"]]
                                                 for e in top["analyses"]]
    for e in top["analyses"]:
        assert f'href="#a-{e["name"]}"' in r.stdout and f'id="a-{e["name"]}"' in r.stdout
    force = json.loads((study_report / "balance" / "summary.json").read_text())
    shown = [float(x) for t, rows in tables.items() if "free force" in t
             for row in rows[1:] for x in row[1:4]]      # force x, y, z (N)
    largest = max(max(max(a) for a in s) for s in force["free_force_N"])
    assert shown and max(shown) == pytest.approx(largest, rel=5e-4)
    shot = tmp_path / "shot.png"
    _chromium(page, tmp_path, "--window-size=1200,1600", f"--screenshot={shot}")
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[0] > 100 and np.std(img[..., :3]) > 0.05        # not a blank page
