"""Reports: tables with units (``tables``), plots that return figures (``plotting``),
the self-contained ``report.html`` (``html``) and safe, atomic writing of a results
folder (``writing``). Nothing here imports the analyses: results are duck-typed."""
