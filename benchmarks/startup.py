"""Start-up latency of the command line against ``python -c "import numpy"``.

Each command runs as a fresh process, best of ``--runs`` (default 5) wall times, in one
run, alternating the commands so that a drift of the machine's speed hits all of them:

- the baseline ``python -c "import numpy"``;
- ``enginemount check problems/table2-example2.yaml``;
- ``enginemount run problems/table2-example2.yaml --out TMP`` (plots and report
  included).

Targets (issue 13): check at most 3x, run at most 6x the baseline. Prints both ratios.

Usage: ``python benchmarks/startup.py [--runs 5] [--against SRC]``

``--against SRC`` times the same two commands on another source tree too (an older
commit's ``src``, e.g. from ``git worktree add``), alternating with this one in the same
run, and prints its ratios beside: a paired comparison on a noisy machine.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "table2-example2.yaml"


#: Byte-code caching as on a user's machine (some sandboxes set PYTHONDONTWRITEBYTECODE,
#: which makes every start compile the package from source).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def wall(cmd: list[str], env: dict | None = None) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env or ENV)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {r.stderr}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--against", type=Path, default=None,
                    help="another source tree to time alternately (PYTHONPATH=SRC)")
    args = ap.parse_args()
    exe = shutil.which("enginemount") or str(Path(sys.executable).parent / "enginemount")
    out = Path(tempfile.mkdtemp()) / "t2"
    cmds = {"numpy": ([sys.executable, "-c", "import numpy"], ENV),
            "check": ([exe, "check", str(PROBLEM)], ENV),
            "run": ([exe, "run", str(PROBLEM), "--out", str(out), "--no-progress"], ENV)}
    if args.against is not None:
        other = ENV | {"PYTHONPATH": str(args.against.resolve())}
        cmds["check (against)"] = (cmds["check"][0], other)
        cmds["run (against)"] = (cmds["run"][0], other)
    for cmd, env in cmds.values():      # warm the file cache and the compile cache
        wall(cmd, env)
    best = {k: float("inf") for k in cmds}
    for _ in range(args.runs):
        for k, (cmd, env) in cmds.items():
            best[k] = min(best[k], wall(cmd, env))
    print(f"best of {args.runs} wall times: import numpy {best['numpy']:.3f} s, "
          f"check {best['check']:.3f} s, run {best['run']:.3f} s")
    print(f"check / numpy = {best['check'] / best['numpy']:.2f} (target <= 3)")
    print(f"run / numpy   = {best['run'] / best['numpy']:.2f} (target <= 6)")
    if args.against is not None:
        print(f"against {args.against}: check {best['check (against)']:.3f} s "
              f"({best['check (against)'] / best['numpy']:.2f}), run "
              f"{best['run (against)']:.3f} s ({best['run (against)'] / best['numpy']:.2f})")
    shutil.rmtree(out.parent, ignore_errors=True)


if __name__ == "__main__":
    main()
