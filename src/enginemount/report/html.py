"""``report.html``: one self-contained page an engineer hands on.

It opens with the verdict and the warnings in plain words, then the engineer's tables
(:mod:`enginemount.report.sections`: the mounts, the modes with the torque-roll axis
and the elastic centre, stability, the optimisation's before and after), the figures
(PNG as data URIs), the accuracy, and, folded away, every CSV table, ``summary.json``
and the problem file. No external file, no script, no network: inline CSS only.

A page is made of sections, one per analysis (:func:`render_section`), with a
navigation bar between them (:func:`render_page`): a study's several analyses make one
page by handing their sections to :func:`render_page` together. Tables longer than
:data:`MAX_ROWS` show their first rows and say where the rest is (the CSV beside it).
"""

from __future__ import annotations

import base64
import html
import json

from enginemount.report.sections import kind_tables, num
from enginemount.report.sections_robust import (
    robust_design_tables,
    robustness_tables,
    sensitivity_tables,
)
from enginemount.report.tables import jsonable

__all__ = ["render_report", "render_section", "render_page", "MAX_ROWS"]

#: Rows of a data table shown on the page; the CSV has all of them.
MAX_ROWS = 200

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 0; color: #222; }
main { margin: 1.5em auto; max-width: 1150px; padding: 0 1em; }
nav { position: sticky; top: 0; background: #234; padding: 0.4em 1em; z-index: 2; }
nav a { color: #fff; margin-right: 1.2em; text-decoration: none; font-size: 0.9em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.3em; border-bottom: 2px solid #48a; }
h3 { font-size: 1.05em; margin-top: 1.4em; }
table { border-collapse: collapse; font-size: 0.82em; margin: 0.5em 0 1.2em; }
caption { text-align: left; font-style: italic; color: #555; padding-bottom: 0.2em; }
td, th { border: 1px solid #ddd; padding: 2px 6px; text-align: right; }
td:first-child, th:first-child { text-align: left; }
th { background: #f2f2f2; position: sticky; top: 2em; }
.verdict { font-size: 1.1em; padding: 0.6em; background: #eef4fa; border-left: 5px solid #48a; }
.warnings li { color: #a40; margin-bottom: 0.3em; } .ok { color: #373; }
pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; font-size: 0.8em; }
img { max-width: 100%; border: 1px solid #eee; } .scroll { max-height: 30em; overflow: auto; }
figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
table.text td { text-align: left; }
"""

_ACCURACY_KEYS = ("accuracy_requested", "error_estimate", "liouville_residual", "steps",
                  "converged", "integrator")


def _data_table(stem: str, table) -> str:
    rows = table.rows
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>"
                   for row in rows[:MAX_ROWS])
    more = (f"<p>{len(rows) - MAX_ROWS} more rows in <code>{html.escape(stem)}.csv</code>."
            f"</p>" if len(rows) > MAX_ROWS else "")
    return (f"<details><summary>{html.escape(stem)}.csv ({len(rows)} rows; units in the "
            f"column names)</summary><div class='scroll'><table><thead><tr>{head}</tr>"
            f"</thead><tbody>{body}</tbody></table></div>{more}</details>")


def _cell(v) -> str:
    return f"{v:.8g}" if isinstance(v, float) else html.escape(str(v))


def _accuracy(summary: dict) -> str:
    found = {k: summary[k] for k in _ACCURACY_KEYS if k in summary}
    if not found:
        return "<p>See the tables: each row carries its own error estimate where the " \
               "analysis has one.</p>"
    items = "".join(f"<li><code>{k}</code>: {html.escape(num(v, 6))}</li>"
                    for k, v in found.items())
    return f"<ul>{items}</ul><p>Error estimates are relative (dimensionless).</p>"


def _verdict(lines: list[str], warnings: list[str]) -> str:
    verdict = html.escape(lines[0]) if lines else ""
    more = "".join(f"<li>{html.escape(x.strip())}</li>" for x in lines[1:])
    warn = ("<ul class='warnings'>" + "".join(f"<li>{html.escape(w)}</li>" for w in warnings)
            + "</ul>") if warnings else "<p class='ok'>No warnings.</p>"
    return (f"<div class='verdict'>{verdict}</div>" + (f"<ul>{more}</ul>" if more else "")
            + f"<h3>Warnings ({len(warnings)})</h3>" + warn)


def render_section(summary: dict, lines: list[str], warnings: list[str],
                   figures_png: dict[str, bytes], tables: dict, anchor: str,
                   problem_text: str | None = None, title: str | None = None) -> str:
    """One analysis as a ``<section id=anchor>``: verdict and warnings, the engineer's
    tables, figures, accuracy, and folded away the data tables, the summary and the
    problem file. ``summary`` is JSON-ready (:func:`~enginemount.report.tables.jsonable`);
    ``title`` the heading (default ``name: kind``)."""
    name = summary.get("name", "results")
    title = title or f"{name}: {summary.get('kind', '')}"
    parts = [f"<section id='{html.escape(anchor)}'>",
             f"<h2>{html.escape(title)}</h2>",
             f"<p>{html.escape(summary.get('description', ''))}</p>",
             f"<p>Formulation <b>{html.escape(str(summary.get('formulation', '')))}</b>, "
             f"model {html.escape(str(summary.get('model', '')))}, enginemount "
             f"{html.escape(str(summary.get('enginemount_version', '')))}.</p>",
             _verdict(lines, warnings), kind_tables(summary), robustness_tables(summary),
             sensitivity_tables(summary), robust_design_tables(summary)]
    if figures_png:
        parts.append("<h3>Figures</h3>")
        for stem, png in figures_png.items():
            data = base64.b64encode(png).decode("ascii")
            parts.append(f"<figure><img alt='{html.escape(stem)}' "
                         f"src='data:image/png;base64,{data}'><figcaption>"
                         f"{html.escape(stem)}.png</figcaption></figure>")
    parts += ["<h3>Accuracy</h3>", _accuracy(summary)]
    if tables:
        parts.append("<h3>Data tables</h3>")
        parts += [_data_table(stem, t) for stem, t in tables.items()]
    parts.append("<details><summary>summary.json</summary><pre>"
                 + html.escape(json.dumps(summary, indent=1)[:200_000]) + "</pre></details>")
    if problem_text is not None:
        parts.append("<details><summary>problem file</summary><pre>"
                     + html.escape(problem_text) + "</pre></details>")
    return "".join(parts) + "</section>"


def render_page(title: str, sections: list[tuple[str, str, str]]) -> str:
    """The page of ``sections``, each ``(anchor, label, html)``, with a navigation bar
    between them."""
    nav = "".join(f"<a href='#{html.escape(a)}'>{html.escape(label)}</a>"
                  for a, label, _ in sections)
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>"
            f"<nav>{nav}</nav><main><h1>{html.escape(title)}</h1>"
            + "".join(s for _, _, s in sections) + "</main></body></html>\n")


def render_report(result, figures_png: dict[str, bytes], problem_text: str | None,
                  summary: dict | None = None, tables: dict | None = None) -> str:
    """The page of one analysis result.

    Parameters
    ----------
    result : AnalysisResult
        Gives ``summary()``, ``tables()``, ``lines()`` and ``warnings``.
    figures_png : dict of str to bytes
        The figures already drawn, as PNG bytes, by file stem.
    problem_text : str or None
        The problem file as the user wrote it.
    summary, tables : optional
        ``result.summary()`` and ``result.tables()`` when already made.
    """
    summary = jsonable(result.summary() if summary is None else summary)
    tables = result.tables() if tables is None else tables
    name = summary.get("name", "results")
    section = render_section(summary, result.lines(), list(getattr(result, "warnings", [])),
                             figures_png, tables, "analysis", problem_text)
    return render_page(f"{name}: {summary.get('kind', '')}",
                       [("analysis", f"{name} ({summary.get('kind', '')})", section)])
