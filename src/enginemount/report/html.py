"""``report.html``: one self-contained page per run.

The problem, the formulation, the verdict, the warnings, the accuracy reached, every
table and every figure (PNG, embedded as data URIs): no external file, no script, no
network. Tables longer than :data:`MAX_ROWS` show their first rows and say where the rest
is (the CSV beside the page).
"""

from __future__ import annotations

import base64
import html
import json

from enginemount.report.tables import jsonable

__all__ = ["render_report", "MAX_ROWS"]

#: Rows of a table shown on the page; the CSV has all of them.
MAX_ROWS = 200

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.8em; margin: 0.5em 0 1.5em; }
td, th { border: 1px solid #ddd; padding: 2px 6px; text-align: right; }
th { background: #f2f2f2; position: sticky; top: 0; }
.verdict { font-size: 1.1em; padding: 0.5em; background: #f6f6f6; border-left: 4px solid #48a; }
.warning { color: #a40; } pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; }
img { max-width: 100%; border: 1px solid #eee; } .scroll { max-height: 30em; overflow: auto; }
"""

_ACCURACY_KEYS = ("accuracy_requested", "error_estimate", "liouville_residual", "steps",
                  "converged", "integrator")


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.8g}"
    return html.escape(str(v))


def _table(stem: str, table) -> str:
    rows = table.rows
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(v)}</td>" for v in row) + "</tr>"
                   for row in rows[:MAX_ROWS])
    more = (f"<p>{len(rows) - MAX_ROWS} more rows in <code>{html.escape(stem)}.csv</code>."
            f"</p>" if len(rows) > MAX_ROWS else "")
    return (f"<h3>{html.escape(stem)}.csv</h3><div class='scroll'><table><thead><tr>{head}"
            f"</tr></thead><tbody>{body}</tbody></table></div>{more}")


def _accuracy(summary: dict) -> str:
    found = {k: summary[k] for k in _ACCURACY_KEYS if k in summary}
    if not found:
        return "<p>See the tables: each row carries its own error estimate where the " \
               "analysis has one.</p>"
    items = "".join(f"<li><code>{k}</code>: {_fmt(v)}</li>" for k, v in found.items())
    return f"<ul>{items}</ul>"


def render_report(result, figures_png: dict[str, bytes], problem_text: str | None,
                  summary: dict | None = None, tables: dict | None = None) -> str:
    """The page of an analysis result.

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
    name = summary.get("name", "results")
    lines = result.lines()
    verdict = lines[0] if lines else ""
    warnings = list(getattr(result, "warnings", []))
    parts = [f"<h1>{html.escape(name)}: {html.escape(summary.get('kind', ''))}</h1>",
             f"<p>{html.escape(summary.get('description', ''))}</p>",
             f"<p>Formulation <b>{html.escape(str(summary.get('formulation', '')))}</b>, "
             f"model {html.escape(str(summary.get('model', '')))}, "
             f"enginemount {html.escape(str(summary.get('enginemount_version', '')))}.</p>",
             f"<div class='verdict'>{html.escape(verdict)}</div>",
             "<pre>" + html.escape("\n".join(lines[1:])) + "</pre>" if len(lines) > 1 else "",
             "<h2>Warnings</h2>",
             ("<ul>" + "".join(f"<li class='warning'>{html.escape(w)}</li>" for w in warnings)
              + "</ul>") if warnings else "<p>None.</p>",
             "<h2>Accuracy</h2>", _accuracy(summary)]
    if figures_png:
        parts.append("<h2>Figures</h2>")
        for stem, png in figures_png.items():
            data = base64.b64encode(png).decode("ascii")
            parts.append(f"<h3>{html.escape(stem)}.png</h3>"
                         f"<img alt='{html.escape(stem)}' src='data:image/png;base64,{data}'>")
    tables = result.tables() if tables is None else tables
    if tables:
        parts.append("<h2>Tables</h2>")
        parts += [_table(stem, t) for stem, t in tables.items()]
    parts.append("<h2>Summary</h2><details><summary>summary.json</summary><pre>"
                 + html.escape(json.dumps(summary, indent=1)[:200_000]) + "</pre></details>")
    if problem_text is not None:
        parts.append("<h2>Problem</h2><pre>" + html.escape(problem_text) + "</pre>")
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(name)}</title><style>{_STYLE}</style></head><body>"
            + "".join(parts) + "</body></html>\n")
