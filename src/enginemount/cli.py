"""Command line: ``enginemount run PROBLEM.yaml`` and ``enginemount check PROBLEM.yaml``.

User mistakes (:class:`~enginemount.errors.EngineMountError`) print one line and exit
with code 2, writing nothing; ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from enginemount.errors import EngineMountError

__all__ = ["main"]

EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 1
#: An optimisation that did not converge or whose optimum failed verification.
EXIT_NOT_CONVERGED = 3


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="enginemount", description="Floquet stability of engines "
                                "on elastic mounts with time-periodic mass and velocity matrices.")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the analysis of a problem file")
    run.add_argument("problem", type=Path, help="problem YAML file")
    run.add_argument("--out", type=Path, default=None,
                     help="output folder (default: results/<name>/)")
    run.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    run.add_argument("--workers", type=int, default=None,
                     help="local processes for sweeps and charts (default: all cores)")
    run.add_argument("--scheduler", default=None,
                     help="Dask scheduler address (tcp://host:8786) for sweeps and charts")
    run.add_argument("--debug", action="store_true", help="show tracebacks")
    chk = sub.add_parser("check", help="validate a problem file without running it")
    chk.add_argument("problem", type=Path, help="problem YAML file")
    chk.add_argument("--debug", action="store_true", help="show tracebacks")
    return p


def _run(args) -> int:
    from enginemount.report.writing import write_outputs
    from enginemount.problem.build import load_problem
    from enginemount.analyses.runner import check_problem, run_problem

    problem = load_problem(args.problem)
    if args.command == "check":
        for line in check_problem(problem):
            print(line)
        return 0
    check_problem(problem)
    from enginemount.analyses import runner

    if args.workers is not None and args.workers < 1:
        from enginemount.errors import ProblemError

        raise ProblemError("--workers", f"must be >= 1, got {args.workers}")
    target = args.out if args.out is not None else Path("results") / problem.name
    checkpoint = target.parent / f".{target.name}.checkpoint"
    runner.EXECUTION.update(workers=args.workers, scheduler=args.scheduler,
                            checkpoint=checkpoint)
    try:
        out = run_problem(problem, progress=False if args.no_progress else None)
    except KeyboardInterrupt:
        print(f"interrupted; finished blocks of points are kept in {checkpoint}/, run the "
              f"same command again to resume", file=sys.stderr)
        return 130
    except EngineMountError:
        import shutil

        shutil.rmtree(checkpoint, ignore_errors=True)
        raise
    files = write_outputs(out, target, args.problem.read_text())
    import shutil

    shutil.rmtree(checkpoint, ignore_errors=True)
    for line in out.lines:
        print(line)
    print(f"wrote {len(files)} files to {target}/")
    if out.exit_code:
        print(f"error: {args.problem}: {out.lines[0] if out.lines else 'run failed'}",
              file=sys.stderr)
    return out.exit_code


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``enginemount`` console script."""
    args = _parser().parse_args(argv)
    try:
        return _run(args)
    except EngineMountError as exc:
        if args.debug:
            raise
        where = f"{args.problem}: " if getattr(args, "problem", None) else ""
        print(f"error: {where}{exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as exc:   # a bug, not a user mistake
        if args.debug:
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the "
              f"traceback, and please report it)", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
