"""Command line: ``enginemount run PROBLEM.yaml`` and ``enginemount check PROBLEM.yaml``.

Exit codes (``docs/cli.md``): 0 done; 2 a user mistake (one line naming the key or the
option, nothing written); 3 results written but not converged or not verified; 130
interrupted (nothing written, finished blocks of points kept for a resume); 1 an
internal error (a bug: please report it, ``--debug`` shows the traceback).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

from enginemount import __version__
from enginemount.errors import (
    EXIT_INTERNAL_ERROR,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USER_ERROR,
    EngineMountError,
    ProblemError,
)

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="enginemount", description="Floquet stability of engines "
                                "on elastic mounts with time-periodic mass and velocity matrices.")
    p.add_argument("--version", action="version", version=f"enginemount {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the analysis of a problem file")
    run.add_argument("problem", type=Path, help="problem YAML file")
    run.add_argument("--out", type=Path, default=None,
                     help="output folder: new, empty, or earlier enginemount results "
                          "(default: results/<name>/)")
    run.add_argument("--no-progress", action="store_true", help="never show a progress bar")
    run.add_argument("--workers", type=int, default=None,
                     help="local processes for sweeps, charts and multi-start "
                     "optimisation (default: all cores)")
    run.add_argument("--scheduler", default=None,
                     help="Dask scheduler address (tcp://host:8786) for sweeps, charts "
                     "and multi-start optimisation")
    run.add_argument("--debug", action="store_true", help="show tracebacks")
    chk = sub.add_parser("check", help="validate a problem file without running it")
    chk.add_argument("problem", type=Path, help="problem YAML file")
    chk.add_argument("--debug", action="store_true", help="show tracebacks")
    return p


def _run(args) -> int:
    # imported here, after argument parsing, so that --help and --version stay instant
    from enginemount.analyses.base import RunContext
    from enginemount.analyses.runner import check_problem, checked_model
    from enginemount.problem.loader import load_problem

    problem = load_problem(args.problem)
    if args.command == "check":
        _, lines = check_problem(problem)
        for line in lines:
            print(line)
        return EXIT_OK

    from enginemount.analyses.runner import run_problem
    from enginemount.execution.checkpoint import Checkpoint
    from enginemount.report.writing import check_target, write_outputs

    if args.workers is not None and args.workers < 1:
        raise ProblemError("--workers", f"must be >= 1, got {args.workers}")
    option = "--out" if args.out is not None else "results folder"
    target = check_target(args.out if args.out is not None
                          else Path("results") / problem.name, option)
    model, _ = checked_model(problem)
    checkpoint = target.parent / f".{target.name}.checkpoint"
    context = RunContext(workers=args.workers, scheduler=args.scheduler,
                         progress=False if args.no_progress else None, checkpoint=checkpoint)
    try:
        result = run_problem(problem, context, model)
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
    files = write_outputs(result, target, args.problem.read_text(), option)
    shutil.rmtree(checkpoint, ignore_errors=True)
    for line in result.lines():
        print(line)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"wrote {len(files)} files to {target}/")
    code = result.exit_code
    if code:
        lines = result.lines()
        print(f"error: {args.problem}: {lines[0] if lines else 'run failed'}", file=sys.stderr)
    return code


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``enginemount`` console script; returns the exit code."""
    args = _parser().parse_args(argv)
    # pydantic validates only our own problem files here: no need for its plugins (a
    # scan of every installed package's entry points at the first validation, 10-25 ms
    # of every command); a user's own setting wins
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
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
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # the reader of our output went away (`| head`): the run itself is done
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except Exception as exc:   # a bug, not a user mistake
        if args.debug:
            raise
        print(f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the "
              f"traceback, and please report it)", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
