"""A study's results folder (``docs/cli.md``, "Studies"): one folder per analysis, each
holding what that analysis writes alone (its ``summary.json``, tables, figures,
``report.html``, its own ``problem.yaml`` and manifest); beside them the study's
``summary.json`` (the analyses and their verdicts), one ``report.html`` with a
navigation bar between the analyses, the study file and the manifest.

The folder is written as a whole, staged and swapped in like any results folder
(:func:`~enginemount.report.writing.write_staged`). A run of one analysis (``--only``)
keeps the other analyses' folders of an earlier run of the study, copied into the new
folder, and marks them as from an earlier run in the summary and the page. The page is
made from the folders' files, so a kept analysis shows as it was written.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

from enginemount import __version__
from enginemount.report.html import render_page, render_section
from enginemount.report.sections import table_html
from enginemount.report.tables import Table, jsonable
from enginemount.report.writing import (
    MANIFEST,
    REPORT,
    write_into,
    write_manifest,
    write_staged,
)

__all__ = ["write_study", "grouped_warnings", "STUDY_KIND"]

#: ``kind`` of a study's own ``summary.json``.
STUDY_KIND = "study"

def _earlier(target: Path, names, study_name: str) -> dict:
    """``{name: (entry, folder)}`` of the analyses ``names`` in earlier results of the
    study ``study_name`` at ``target`` (none when it holds none, or another study's)."""
    try:
        old = json.loads((target / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(old, dict) or old.get("kind") != STUDY_KIND \
            or old.get("name") != study_name:
        return {}
    entries = {e.get("name"): e for e in old.get("analyses", ()) if isinstance(e, dict)}
    return {n: (entries[n], target / n) for n in names
            if n in entries and (target / n / MANIFEST).is_file()}


def _number(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def _section(folder: Path, entry: dict, anchor: str, study_name: str) -> str:
    """The page section of one analysis folder, from its files."""
    summary = json.loads((folder / "summary.json").read_text())
    tables = {}
    for path in sorted(folder.glob("*.csv")):
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
        tables[path.stem] = Table(tuple(rows[0]), [[_number(x) for x in r] for r in rows[1:]])
    pngs = {p.stem: p.read_bytes() for p in sorted(folder.glob("*.png"))}
    when = "" if entry.get("this_run", True) else " (from an earlier run of the study)"
    title = f"{entry['name']}: {entry['kind']}{when}"
    return render_section(summary, entry.get("lines") or [], entry.get("warnings") or [],
                          pngs, tables, anchor, title=f"{study_name} / {title}")


def _overview(summary: dict, problem_text: str | None) -> str:
    rows = []
    for e in summary["analyses"]:
        link = f"<a href='#a-{e['name']}'>{e['name']}</a>"
        rows.append([link, e["kind"], _escape(e.get("verdict", "")),
                     str(len(e.get("warnings") or [])), str(e.get("exit_code", "")),
                     "this run" if e.get("this_run", True) else "an earlier run (kept)"])
    table = table_html("the analyses of the study and their verdicts",
                       ["analysis", "kind", "verdict", "warnings", "exit code", "from"], rows,
                       "text")
    shared = summary.get("warnings") or []
    warn = ("<h3>Warnings</h3><ul class='warnings'>" + "".join(
        f"<li>{_escape(w)}</li>" for w in shared) + "</ul>") if shared else \
        "<p class='ok'>No warnings.</p>"
    folded = ("" if problem_text is None else "<details><summary>study file</summary><pre>"
              + _escape(problem_text) + "</pre></details>")
    return (f"<section id='study-overview'><h2>Overview</h2>"
            f"<p>{_escape(summary.get('description', ''))}</p><p>{len(rows)} analyses of one "
            f"engine, its mounts and load cases; each folder <code>&lt;analysis&gt;/</code> "
            f"holds what that analysis writes alone. Exit code 0: done; 3: written but not "
            f"converged or not verified.</p>{table}{warn}{folded}</section>")


def _escape(text: str) -> str:
    import html

    return html.escape(str(text))


def grouped_warnings(found, names) -> list[str]:
    """``(analysis name, warning)`` pairs as one line per warning, in order, naming the
    analyses it is of (``all analyses`` where it is of every one of ``names``: a warning
    about the engine, the mounts or the load cases they share)."""
    by: dict[str, list[str]] = {}
    for name, w in found:
        who = by.setdefault(w, [])
        if name not in who:
            who.append(name)
    names = list(names)
    return [("all analyses" if len(names) > 1 and len(who) == len(names) else ", ".join(who))
            + f": {w}" for w, who in by.items()]


def _stale(kept: dict, views) -> dict:
    """The kept analyses' entries, each marked ``stale`` (with a warning) where its
    folder's ``problem.yaml`` is not the view the study file gives it now."""
    out = {}
    for name, (entry, folder) in kept.items():
        entry = entry | {"this_run": False}
        try:
            was = (folder / "problem.yaml").read_text()
        except OSError:
            was = None
        if views is not None and name in views and was != views[name]:
            entry = entry | {"stale": True, "warnings": list(entry.get("warnings") or ()) + [
                f"kept from an earlier run of the study on other inputs (the study file's "
                f"engine, mounts, load cases or this analysis' keys have changed since): "
                f"run it again (--only {name}) or the whole study"]}
        out[name] = entry
    return out


def write_study(result, target: Path, problem_text: str | None = None,
                option: str = "--out", order=None, keep_earlier: bool = False,
                views=None) -> list[Path]:
    """Write a study's results (a ``StudyResult``: ``names``, ``results``, ``entries()``,
    ``problem_texts()``, ``models_built``, ``study``) to ``target``; return the files and
    folders at its top.

    Parameters
    ----------
    order : sequence of str, optional
        Every analysis of the study, in its order (default: those of ``result``).
    keep_earlier : bool
        Keep the folders of the analyses of ``order`` that ``result`` did not run from an
        earlier run of the study at ``target`` (``--only``).
    views : dict, optional
        Every analysis' view as the study file gives it now (``view_texts``): a kept
        folder whose ``problem.yaml`` differs is marked ``stale`` and warned.
    """
    target = Path(target)
    order = list(order or result.names)
    fresh = {e["name"]: e | {"this_run": True} for e in result.entries()}
    kept = (_earlier(target, [n for n in order if n not in fresh], result.study.name)
            if keep_earlier else {})
    texts = result.problem_texts()

    def fill(stage: Path) -> None:
        for name, r in zip(result.names, result.results, strict=True):
            (stage / name).mkdir()
            write_into(stage / name, r, texts.get(name))
        for name, (_, folder) in kept.items():
            shutil.copytree(folder, stage / name)
        old = _stale(kept, views)
        entries = [fresh[n] if n in fresh else old[n] for n in order
                   if n in fresh or n in old]
        summary = {"name": result.study.name, "description": result.study.description,
                   "kind": STUDY_KIND, "enginemount_version": __version__,
                   "analyses": entries, "models_built": result.models_built,
                   "exit_code": max((e["exit_code"] for e in entries), default=0),
                   "warnings": grouped_warnings([(e["name"], w) for e in entries
                                                 for w in e.get("warnings") or ()],
                                                [e["name"] for e in entries])}
        with open(stage / "summary.json", "w") as fh:
            json.dump(jsonable(summary), fh, indent=2)
            fh.write("\n")
        if problem_text is not None:
            (stage / "problem.yaml").write_text(problem_text)
        sections = [("study-overview", "study", _overview(summary, problem_text))]
        sections += [(f"a-{e['name']}", e["name"], _section(stage / e["name"], e,
                                                            f"a-{e['name']}",
                                                            summary["name"]))
                     for e in entries]
        (stage / REPORT).write_text(render_page(f"{summary['name']}: study", sections))
        write_manifest(stage)

    return write_staged(target, fill, option)
