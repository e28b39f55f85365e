"""Writing results: JSON, CSV with units in column names, PNG; all or nothing, and never
over a user's files.

A results folder is marked by :data:`MANIFEST` (the tool, its version and the files it
wrote). :func:`check_target` accepts only an absent path, an empty folder, or a folder
with that manifest holding only the files it lists (this tool's earlier results);
anything else is an
:class:`OutputError` (exit code 2), and nothing is touched. Files are written into a
hidden staging folder beside the target, which replaces the target only when every
file has been written (the earlier results are renamed aside, the new ones renamed in,
the old ones removed), so a failed or interrupted run leaves the earlier results or
none, never half of them.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from enginemount import __version__
from enginemount.errors import EngineMountError
from enginemount.report.figure import speed_axes_in
from enginemount.report.html import render_report
from enginemount.report.roundoff import table_shown
from enginemount.report.tables import jsonable, with_typed_speeds

__all__ = ["write_outputs", "write_staged", "write_into", "write_manifest", "check_target",
           "OutputError", "MANIFEST", "REPORT", "OS_METADATA"]

#: Name of the manifest file that marks a folder as this tool's results.
MANIFEST = "manifest.json"
#: The self-contained page of every results folder.
REPORT = "report.html"
#: What file managers write into a folder they show (replaced with the results).
OS_METADATA = frozenset({".DS_Store", "Thumbs.db", "desktop.ini"})


class OutputError(EngineMountError):
    """The output folder cannot be used without harming what is there."""


def _manifest(path: Path) -> tuple[str, set]:
    """``(state, files)`` of ``path``'s :data:`MANIFEST`: ``"ours"`` and the files it
    lists, ``"missing"``, or ``"unreadable"`` (not JSON, or not this tool's)."""
    try:
        text = (path / MANIFEST).read_text()
    except FileNotFoundError:
        return "missing", set()
    except OSError:
        return "unreadable", set()
    try:
        data = json.loads(text)
    except ValueError:
        return "unreadable", set()
    if not (isinstance(data, dict) and data.get("tool") == "enginemount"
            and isinstance(data.get("files"), list)):
        return "unreadable", set()
    return "ours", {str(f) for f in data["files"]}


def check_target(target: str | Path, option: str = "--out") -> Path:
    """Check that results may be written to ``target``; return it as a Path.

    Accepted: a path that does not exist (its parent is created when writing), an
    empty folder, or a folder holding :data:`MANIFEST` and only the files it lists
    (earlier results of this tool, which are replaced), besides the file managers' own
    :data:`OS_METADATA`. Refused with :class:`OutputError`, touching nothing: a file, a
    folder with other content, earlier results with files added, a foreign or unreadable
    manifest, earlier results this process may not rename, the current folder or one of
    its parents, a path under a file, and a place where no folder can be made.

    Parameters
    ----------
    target : str or Path
    option : str
        How the user named the folder, for the message.
    """
    target = Path(target)
    shown = f"{option} {target}"
    resolved = target.resolve()
    cwd = Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise OutputError(f"{shown}: is the current folder or one of its parents; give a "
                          f"new folder, e.g. {option} results/run1")
    if target.is_symlink() or (target.exists() and not target.is_dir()):
        raise OutputError(f"{shown}: is a file, not a folder; give a folder that does not "
                          f"exist yet")
    if target.is_dir():
        try:
            entries = [p.name for p in target.iterdir()]
        except OSError as exc:
            raise OutputError(f"{shown}: cannot read the folder ({exc.strerror})") from None
        if entries:
            state, listed = _manifest(target)
            if state == "missing":
                raise OutputError(f"{shown}: the folder holds files that enginemount did "
                                  f"not write (no {MANIFEST}); give an empty or new folder")
            if state == "unreadable":
                raise OutputError(f"{shown}: its {MANIFEST} is not one enginemount wrote "
                                  f"(unreadable or changed); give an empty or new folder")
            foreign = sorted(set(entries) - listed - OS_METADATA)
            if foreign:
                shown_names = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
                raise OutputError(f"{shown}: earlier results with files enginemount did not "
                                  f"write ({shown_names}), which replacing them would "
                                  f"delete; move those away or give another folder")
            _check_folders(target, entries, shown)
        _check_writable(target.parent if target.parent != target else target, shown)
        if entries and not os.access(target, os.W_OK | os.X_OK):
            raise OutputError(f"{shown}: cannot replace the earlier results (no write "
                              f"permission on the folder); give another folder")
        return target
    # absent: the nearest existing ancestor must be a folder we can write into
    probe = target.parent
    while not probe.exists():
        if probe.is_symlink():      # a dangling link on the way
            raise OutputError(f"{shown}: {probe} is a broken link")
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(f"{shown}: {probe} is a file, so no folder can be made under it")
    _check_writable(probe, shown)
    return target


def _check_folders(target: Path, entries, shown: str) -> None:
    """The folders a study's results list (one per analysis) hold only what their own
    manifests list, and have one."""
    for name in entries:
        sub = target / name
        if name in OS_METADATA or sub.is_symlink() or not sub.is_dir():
            continue
        state, listed = _manifest(sub)
        try:
            inside = {p.name for p in sub.iterdir()}
        except OSError as exc:
            raise OutputError(f"{shown}: cannot read {name}/ ({exc.strerror})") from None
        foreign = sorted(inside - listed - OS_METADATA) if state == "ours" else sorted(inside)
        if state != "ours" or foreign:
            what = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
            raise OutputError(f"{shown}: its folder {name}/ holds files enginemount did not "
                              f"write ({what or 'no ' + MANIFEST}), which replacing the "
                              f"results would delete; move those away or give another folder")
        _check_folders(sub, inside, shown)


def _check_writable(folder: Path, shown: str) -> None:
    try:
        fd, name = tempfile.mkstemp(prefix=".enginemount-probe-", dir=folder)
    except OSError as exc:
        raise OutputError(f"{shown}: cannot write in {folder} ({exc.strerror})") from None
    os.close(fd)
    os.unlink(name)


def write_outputs(result, target: Path, problem_text: str | None = None,
                  option: str = "--out") -> list[Path]:
    """Write an analysis result to the folder ``target``; return the files written.

    ``result`` gives ``summary()``, ``tables()``, ``figures()`` and ``files()`` (see
    :class:`enginemount.analyses.base.AnalysisResult`). ``target`` is checked again by
    :func:`check_target` once the files are written, just before it is replaced: if it
    is refused then (something was added to it during the run) or cannot be replaced,
    the results are kept in a new folder beside it, named in the :class:`OutputError`.
    """
    return write_staged(target, lambda stage: write_into(stage, result, problem_text), option)


def write_staged(target: Path, fill, option: str = "--out") -> list[Path]:
    """Check ``target``, let ``fill(stage)`` write into a hidden staging folder beside it,
    and put the stage in its place (:func:`write_outputs`); return the files and folders
    at the top of the new ``target``."""
    target = check_target(target, option)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(stage, 0o777 & ~mask)     # a results folder, not a private temp folder
    except OSError as exc:
        raise OutputError(f"{option} {target}: cannot create the folder "
                          f"({exc.strerror})") from None
    try:
        fill(stage)
        written = sorted(p.name for p in stage.iterdir())
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    try:
        check_target(target, option)         # changed during the run?
        _replace(stage, target)
    except (OutputError, OSError) as exc:
        # refused now (files added meanwhile), or a folder the system will not rename or
        # remove (immutable, a mount point): what was there stays, the results are kept
        why = str(exc) if isinstance(exc, OutputError) else \
            f"{option} {target}: cannot replace the folder ({exc.strerror or exc})"
        kept = _keep_aside(stage, target)
        where = f"; the results are in {kept}/" if kept else "; the results were not kept"
        raise OutputError(why + where) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return [target / name for name in written]


def write_into(stage: Path, result, problem_text: str | None) -> None:
    """Every file of one analysis result, with its report and manifest, into ``stage``."""
    summary = result.summary()
    with open(stage / "summary.json", "w") as fh:
        json.dump(jsonable(summary), fh, indent=2)
        fh.write("\n")
    tables = {stem: table_shown(with_typed_speeds(t, summary.get("speed_unit")))
              for stem, t in result.tables().items()}   # + rpm where typed; round-off 0
    for stem, table in tables.items():
        with open(stage / f"{stem}.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(table.columns)
            for row in table.rows:
                w.writerow([_fmt(v) for v in row])
    pngs = {}
    for stem, fig in result.figures().items():
        speed_axes_in(fig, summary.get("speed_unit"))       # rpm axes where typed in rpm
        fig.savefig(stage / f"{stem}.png", dpi=120)   # Agg; not a pyplot figure: no close
        pngs[stem] = (stage / f"{stem}.png").read_bytes()
    if problem_text is not None:
        (stage / "problem.yaml").write_text(problem_text)
    for fname, text in result.files().items():
        (stage / fname).write_text(text)
    (stage / REPORT).write_text(render_report(result, pngs, problem_text, summary, tables))
    write_manifest(stage)


def write_manifest(stage: Path) -> None:
    """The :data:`MANIFEST` of ``stage``, listing everything in it (files and folders)."""
    files = sorted(p.name for p in stage.iterdir()) + [MANIFEST]
    (stage / MANIFEST).write_text(json.dumps(
        {"tool": "enginemount", "version": __version__, "files": sorted(files)}, indent=2) + "\n")


def _keep_aside(stage: Path, target: Path) -> Path | None:
    """Rename the staged results to the first free ``<target>.results-<k>`` beside the
    target (None, and the stage removed, if that fails too)."""
    for k in range(1, 1000):
        aside = target.with_name(f"{target.name}.results-{k}")
        if not aside.exists():
            try:
                stage.rename(aside)
                return aside
            except OSError:
                break
    shutil.rmtree(stage, ignore_errors=True)
    return None


def _replace(stage: Path, target: Path) -> None:
    """Move the staged folder to ``target``: renamed in when ``target`` is absent or an
    empty folder (removed first), or swapped with this tool's earlier results."""
    if not target.exists():
        stage.rename(target)
        return
    if not any(target.iterdir()):
        target.rmdir()
        stage.rename(target)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
    try:
        target.rename(old / target.name)
    except BaseException:
        old.rmdir()                            # nothing moved: the earlier results stay
        raise
    try:
        stage.rename(target)
    except BaseException:
        (old / target.name).rename(target)     # put the earlier results back
        shutil.rmtree(old, ignore_errors=True)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, (np.bool_, bool)):
        return str(bool(v)).lower()
    return v
