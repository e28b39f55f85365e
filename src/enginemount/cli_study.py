"""The command line for a study (``docs/cli.md``, "Studies"): ``enginemount run
STUDY.yaml [--only NAME]`` runs its analyses into ``results/<name>/<analysis name>/``
(``--out OUT``: ``OUT/<analysis name>/``) with the study's ``summary.json`` and one
``report.html``; ``enginemount check STUDY.yaml`` checks them all.

Every analysis is checked, and its model built, before the first one runs; the results
are written once all have run (all or nothing, as for one analysis). The exit codes are
those of one analysis, the largest over the study's.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from enginemount.errors import EXIT_INTERRUPTED, EXIT_OK, EngineMountError, ProblemError

__all__ = ["run_study_command"]


def _progress(i: int, n: int, problem) -> None:
    print(f"[{i + 1}/{n}] {problem.analysis_name} ({problem.kind})", file=sys.stderr,
          flush=True)


def _stale_warnings(target: Path) -> list[str]:
    """The warnings of the analyses kept from an earlier run on other inputs, from the
    study summary just written."""
    import json

    top = json.loads((target / "summary.json").read_text())
    return [f"{e['name']}: {e['warnings'][-1]}" for e in top["analyses"] if e.get("stale")]


def run_study_command(args, study) -> int:
    """``run`` or ``check`` of the study read from ``args.problem``."""
    from enginemount.analyses.study import ModelCache, check_study, run_study, view_texts

    full = study
    study = study.only(args.only)
    if args.command == "check":
        for line in check_study(study):
            print(line)
        return EXIT_OK

    from enginemount.analyses.base import RunContext
    from enginemount.execution.checkpoint import Checkpoint
    from enginemount.report.study import write_study
    from enginemount.report.writing import check_target

    if args.workers is not None and args.workers < 1:
        raise ProblemError("--workers", f"must be >= 1, got {args.workers}")
    option = "--out" if args.out is not None else "results folder"
    target = check_target(args.out if args.out is not None else Path("results") / study.name,
                          option)
    checkpoint = target.parent / f".{target.name}.checkpoint"
    context = RunContext(workers=args.workers, scheduler=args.scheduler,
                         progress=False if args.no_progress else None, checkpoint=checkpoint)
    try:
        result = run_study(study, context, ModelCache(),
                           on_start=None if len(study.problems) == 1 else _progress)
    except KeyboardInterrupt:
        if Checkpoint(checkpoint).files():
            print(f"interrupted; nothing written. Finished blocks of points are kept in "
                  f"{checkpoint}/: run the same command again to resume", file=sys.stderr)
        else:
            shutil.rmtree(checkpoint, ignore_errors=True)
            print("interrupted; nothing written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except EngineMountError:
        shutil.rmtree(checkpoint, ignore_errors=True)
        raise
    files = write_study(result, target, args.problem.read_text(), option, full.names,
                        keep_earlier=args.only is not None, views=view_texts(full))
    shutil.rmtree(checkpoint, ignore_errors=True)
    for line in result.lines():
        print(line)
    for warning in result.warnings + _stale_warnings(target):
        print(f"warning: {warning}", file=sys.stderr)
    folders = [f for f in files if f.is_dir()]
    kept = len(folders) - len(result.results)
    print(f"wrote {target}/: {len(folders)} analysis folder{'s' if len(folders) != 1 else ''}"
          f" ({len(result.results)} run now" + (f", {kept} kept from an earlier run" if kept
                                                 else "")
          + "), the study's summary.json and report.html")
    code = result.exit_code
    if code:
        bad = [e for e in result.entries() if e["exit_code"]]
        print(f"error: {args.problem}: " + "; ".join(f"{e['name']}: {e['verdict']}"
                                                     for e in bad), file=sys.stderr)
    return code
