"""Compare regenerated results with earlier ones: every CSV column and ``summary.json`` key
the earlier results had must hold the same value, bit for bit, except the keys changed by
design (the wall times ``wall_time_s`` and ``solver_wall_time_s``, unit texts, the
sweeps' refined intervals, the optimiser's count of term evaluations, and a CSV cell of
a force, moment or length that the round-off rule of ``enginemount.report.roundoff`` now
writes 0, with its phase). New files, new columns and new keys are allowed.

Usage::

    mkdir -p /tmp/old && git archive <old-commit> results | tar -x -C /tmp/old
    python benchmarks/compare_results.py /tmp/old/results results
    python benchmarks/compare_results.py results/figure8 /tmp/out  # one folder against one
    python benchmarks/compare_results.py --quick      # results/ against itself: all identical

Every folder holding a ``summary.json`` under the first argument (the argument itself
included, a study's analysis folders included) is compared with the folder of the same
relative path under the second. Where there is none, it says so and exits 2: a
comparison of nothing is not a pass.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from enginemount.report.roundoff import ROUND_OFF, column_quantity, phase_column

#: Keys changed by design: wall times (and the console lines of a study's summary, which
#: print them), unit texts, the sweeps' refined intervals, and the optimiser's count of
#: term evaluations (work, not a result: it moves with the multi-start's lanes).
SKIP = {"solver_wall_time_s", "wall_time_s", "units", "unstable_intervals_hz", "lines",
        "term_evaluations"}


def compare(a, b, path: str, out: list[str]) -> None:
    """Append to ``out`` every place where ``b`` lacks or changes a value of ``a``."""
    if isinstance(a, dict):
        if not isinstance(b, dict):
            out.append(path)
            return
        for k in a:
            if k in SKIP:
                continue
            if k not in b:
                out.append(f"{path}.{k} missing")
            else:
                compare(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            out.append(f"{path}: length")
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            compare(x, y, f"{path}[{i}]", out)
    elif a != b and not (a != a and b != b):          # NaN equals NaN here
        out.append(f"{path}: {a!r} != {b!r}")


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _scales(rows: list[dict]) -> dict[str, float]:
    """The largest magnitude of each quantity of a table, as the writers' round-off rule
    groups them (``enginemount.report.roundoff``: every column of one suffix)."""
    out: dict[str, float] = {}
    for row in rows:
        for c, text in row.items():
            g = column_quantity(c)
            v = _number(text) if g else None
            if v is not None and v == v and abs(v) != float("inf"):
                out[g] = max(out.get(g, 0.0), abs(v))
    return out


def _shown_as_zero(c: str, old: str, new: str, scales: dict) -> bool:
    """A cell the round-off rule now writes 0: the old value below ``ROUND_OFF`` times
    its quantity's largest magnitude (a change by design)."""
    g = column_quantity(c)
    a, b = _number(old), _number(new)
    return (g is not None and a is not None and b == 0.0
            and abs(a) < ROUND_OFF * scales.get(g, 0.0))


def _phase_of_zero(c: str, new: str, row_old: dict, row_new: dict, scales: dict) -> bool:
    """A phase column (``mount1_phase_x_deg``) written 0 because its amplitude
    (``mount1_x_N``) is now written 0 as round-off."""
    if _number(new) != 0.0:
        return False
    cols = list(row_old)
    return any(phase_column(amp, cols) == cols.index(c)
               and _shown_as_zero(amp, row_old[amp], row_new.get(amp) or "", scales)
               for amp in cols if column_quantity(amp) not in (None, "_deg"))


def compare_csv(f: Path, g: Path, out: list[str]) -> None:
    with open(f) as fa, open(g) as fb:
        ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    if len(ra) != len(rb):
        out.append(f"{f.name}: {len(ra)} rows against {len(rb)}")
        return
    scales = _scales(ra)
    for i, (x, y) in enumerate(zip(ra, rb, strict=True)):
        bad = [c for c in x if x[c] != y.get(c)
               and not _shown_as_zero(c, x[c], y.get(c) or "", scales)
               and not _phase_of_zero(c, y.get(c) or "", x, y, scales)]
        if bad:
            out.append(f"{f.name} row {i} column {bad[0]}: {x[bad[0]]} against {y.get(bad[0])}")
            return


def main(argv: list[str]) -> int:
    if argv == ["--quick"]:
        argv = [str(Path(__file__).resolve().parents[1] / "results")] * 2
    if len(argv) != 2:
        print(__doc__)
        return 2
    old, new = Path(argv[0]), Path(argv[1])
    folders = result_folders(old)
    if not folders:
        print(f"{old}: no results folder (none holds a summary.json): nothing compared")
        return 2
    differ = 0
    for folder in folders:
        name = folder.relative_to(old).as_posix()
        diffs: list[str] = []
        other = new / folder.relative_to(old)
        if not (other / "summary.json").exists():
            print(f"{name}: missing")
            differ += 1
            continue
        for f in sorted(x for x in folder.iterdir() if x.is_file()):
            g = other / f.name
            if f.suffix in (".json", ".csv", ".yaml") and not g.exists():
                diffs.append(f"{f.name} missing")
            elif f.suffix == ".json":
                compare(json.loads(f.read_text()), json.loads(g.read_text()), f.name, diffs)
            elif f.suffix == ".csv":
                compare_csv(f, g, diffs)
            elif f.suffix == ".yaml" and f.read_text() != g.read_text():
                diffs.append(f.name)
        print(f"{name}: {'identical' if not diffs else '; '.join(diffs[:4])}")
        differ += bool(diffs)
    print(f"{len(folders)} folder(s) compared, {differ} differ")
    return 1 if differ else 0


def result_folders(root: Path) -> list[Path]:
    """``root`` and every folder below it that holds a ``summary.json``, sorted."""
    if not root.is_dir():
        return []
    return sorted(p for p in (root, *root.rglob("*"))
                  if p.is_dir() and (p / "summary.json").is_file())


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
