"""Writing results: JSON, CSV with units in column names, PNG; all or nothing.

Files are written into a hidden staging folder beside the target, which replaces
the target only when every file has been written, so a failed run leaves no half
results.
"""

from __future__ import annotations

import csv
import json
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Table", "RunOutput", "unit_suffix", "write_outputs", "jsonable"]


def unit_suffix(unit: str) -> str:
    """Column-name form of a unit: ``kg*m^2 -> kg_m2``, ``N/m -> N_per_m``, ``1 -> dimless``."""
    if unit in ("1", ""):
        return "dimless"
    s = unit.replace("^", "").replace("*", "_").replace("/", "_per_")
    return "hz" if s == "Hz" else s


@dataclass(frozen=True)
class Table:
    """A CSV table: column names (with units) and rows."""

    columns: tuple
    rows: list


@dataclass
class RunOutput:
    """Everything a run produces before it is written."""

    summary: dict
    tables: dict = field(default_factory=dict)    # file stem -> Table
    figures: dict = field(default_factory=dict)   # file stem -> matplotlib Figure
    lines: list = field(default_factory=list)     # what the CLI prints
    extra_files: dict = field(default_factory=dict)  # file name -> text
    exit_code: int = 0                            # non-zero: results written, run failed


def jsonable(obj):
    """Convert numpy values (and complex numbers as [re, im]) for json."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if np.isfinite(v) else str(v)
    return obj


def write_outputs(out: RunOutput, target: Path, problem_text: str | None = None) -> list[Path]:
    """Write ``out`` to the folder ``target`` (replacing it); return the files written."""
    import matplotlib.pyplot as plt

    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        with open(stage / "summary.json", "w") as fh:
            json.dump(jsonable(out.summary), fh, indent=2)
            fh.write("\n")
        for stem, table in out.tables.items():
            with open(stage / f"{stem}.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(table.columns)
                for row in table.rows:
                    w.writerow([_fmt(v) for v in row])
        for stem, fig in out.figures.items():
            fig.savefig(stage / f"{stem}.png", dpi=120)
            plt.close(fig)
        if problem_text is not None:
            (stage / "problem.yaml").write_text(problem_text)
        for fname, text in out.extra_files.items():
            (stage / fname).write_text(text)
        written = sorted(p.name for p in stage.iterdir())
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
            target.rename(old / target.name)
            stage.rename(target)
            shutil.rmtree(old)
        else:
            stage.rename(target)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return [target / name for name in written]


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (np.bool_, bool)):
        return str(bool(v)).lower()
    return v
