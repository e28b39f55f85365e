"""Start-up latency of the command line against ``python -c "import numpy"``.

Each command runs as a fresh process, best of ``--runs`` (default 5) wall times, in one
run, alternating the commands so that a drift of the machine's speed hits all of them:

- the baseline ``python -c "import numpy"``;
- ``enginemount check TMP/table2-example1.yaml``;
- ``enginemount run TMP/table2-example1.yaml --out TMP`` (plots and report included).

(A single-analysis file, the multipliers of the paper's Table 2, first example: the
analysis ``table2-example1`` of ``problems/table2-example1-study.yaml`` as a file of its
own, its view, written to the temporary folder TMP. It was the bundled file
``table2-example1.yaml`` with the same keys until that became the study's analysis; before
that the measured file was ``table2-example2.yaml``, the same kind on the same engine
with one crank inertia changed, now the analysis ``table2-example2`` of
``problems/paper-engine-study.yaml``; the numbers in docs/performance.md before that
change are of that file.)

Targets (issue 13): check at most 3x, run at most 6x the baseline. Prints both ratios.

It also times two *floors*: what the libraries that each command needs cost by themselves,
without a line of enginemount's numerics, in the same alternating run:

- ``libraries of check``: import numpy, PyYAML and CasADi, define one pydantic model and
  validate one document with it (the problem schema is pydantic models);
- ``libraries of run``: the same, plus matplotlib imported as ``report/figure.py`` imports
  it and one figure like the run's multipliers plot (5 x 5 in, constrained
  layout, a 400-point circle, markers, two reference lines, labels, title, legend) saved as
  PNG at 120 dpi.

A command cannot be faster than its floor: the target minus the floor is what is left
for enginemount's own work (its modules, reading and validating the file, building the
model, the analysis, writing the results), printed beside what that work takes now.

Usage: ``python benchmarks/startup.py [--runs 5] [--against SRC] [--detail] [--quick]``

``--quick``: one run of each command and no warm-up (checks that the benchmark runs, as
the test suite does; it measures nothing).

``--detail`` adds two more floors: numpy + PyYAML + CasADi alone, and the run's libraries
without pydantic (what a schema on another validator would leave).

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
#: The study and its analysis whose view is timed (the module docstring).
STUDY, ANALYSIS = ROOT / "problems" / "table2-example1-study.yaml", "table2-example1"


#: Byte-code caching as on a user's machine (some sandboxes set PYTHONDONTWRITEBYTECODE,
#: which makes every start compile the package from source).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
#: The floors run with pydantic's plugins off, as the command line does.
FLOOR_ENV = ENV | {"PYDANTIC_DISABLE_PLUGINS": "__all__"}


#: numpy, PyYAML and CasADi, and one YAML document read.
LIBS_BASE = """
import numpy, yaml, casadi
yaml.safe_load("mass: 12200")
"""

#: One pydantic model validated, after numpy, PyYAML and CasADi are imported.
LIBS_CHECK = """
import numpy, yaml, casadi
from pydantic import BaseModel, ConfigDict, Field
class Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    mass: float = Field(gt=0)
    name: str = "engine"
Spec.model_validate(yaml.safe_load("mass: 12200"))
"""

#: The run's figure, drawn with matplotlib imported as enginemount's report/figure.py does.
LIBS_RUN = LIBS_CHECK + """
import io, sys
sys.path.insert(0, SRC)
from enginemount.report.figure import subplots
import numpy as np
fig, ax = subplots(figsize=(5, 5), layout="constrained")
th = np.linspace(0, 2 * np.pi, 400)
ax.plot(np.cos(th), np.sin(th), color="0.6", lw=1, label="unit circle")
b = 0.9 * np.exp(1j * np.linspace(0.3, 6.0, 12))
ax.plot(b.real, b.imag, "o", color="C0", label="|b| <= 1")
ax.set_aspect("equal"); ax.set_xlim(-1.15, 1.15); ax.set_ylim(-1.15, 1.15)
ax.axhline(0, color="0.85", lw=0.8); ax.axvline(0, color="0.85", lw=0.8)
ax.set_xlabel("Re b (dimensionless)"); ax.set_ylabel("Im b (dimensionless)")
ax.set_title("Floquet multipliers, j = 0.9000000"); ax.legend(loc="lower left", fontsize=8)
fig.savefig(io.BytesIO(), format="png", dpi=120)
"""


def wall(cmd: list[str], env: dict | None = None) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env or ENV)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {r.stderr}")
    return dt


def single_file(folder: Path) -> Path:
    """The analysis ``ANALYSIS`` of ``STUDY`` as a file of its own (what its results
    folder's ``problem.yaml`` holds), written to ``folder``."""
    import yaml

    from enginemount.problem import load_problem

    path = folder / f"{ANALYSIS}.yaml"
    path.write_text(yaml.safe_dump(load_problem(STUDY, ANALYSIS).source, sort_keys=False))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--detail", action="store_true",
                    help="also the floors without pydantic")
    ap.add_argument("--against", type=Path, default=None,
                    help="another source tree to time alternately (PYTHONPATH=SRC)")
    ap.add_argument("--quick", action="store_true", help="one run, no warm-up")
    args = ap.parse_args()
    if args.quick:
        args.runs = 1
    exe = shutil.which("enginemount") or str(Path(sys.executable).parent / "enginemount")
    out = Path(tempfile.mkdtemp()) / "t2"
    problem = single_file(out.parent)
    cmds = {"numpy": ([sys.executable, "-c", "import numpy"], ENV),
            "check": ([exe, "check", str(problem)], ENV),
            "run": ([exe, "run", str(problem), "--out", str(out), "--no-progress"], ENV),
            "libraries of check": ([sys.executable, "-c", LIBS_CHECK], FLOOR_ENV),
            "libraries of run": ([sys.executable, "-c",
                                  LIBS_RUN.replace("SRC", repr(str(ROOT / "src")))], FLOOR_ENV)}
    if args.detail:
        cmds["numpy, PyYAML, CasADi"] = ([sys.executable, "-c", "import numpy, yaml, casadi"],
                                         FLOOR_ENV)
        cmds["libraries of run without pydantic"] = (
            [sys.executable, "-c", LIBS_RUN.replace(LIBS_CHECK, LIBS_BASE)
             .replace("SRC", repr(str(ROOT / "src")))], FLOOR_ENV)
    if args.against is not None:
        other = ENV | {"PYTHONPATH": str(args.against.resolve())}
        cmds["check (against)"] = (cmds["check"][0], other)
        cmds["run (against)"] = (cmds["run"][0], other)
    for cmd, env in cmds.values() if not args.quick else ():
        wall(cmd, env)                   # warm the file cache and the compile cache
    best = {k: float("inf") for k in cmds}
    for _ in range(args.runs):
        for k, (cmd, env) in cmds.items():
            best[k] = min(best[k], wall(cmd, env))
    print(f"best of {args.runs} wall times: import numpy {best['numpy']:.3f} s, "
          f"check {best['check']:.3f} s, run {best['run']:.3f} s")
    print(f"check / numpy = {best['check'] / best['numpy']:.2f} (target <= 3)")
    print(f"run / numpy   = {best['run'] / best['numpy']:.2f} (target <= 6)")
    for k, target in (("check", 3), ("run", 6)):
        floor = best[f"libraries of {k}"] / best["numpy"]
        left = (target - floor) * best["numpy"]
        print(f"floor of {k:5s} = {floor:.2f} (its libraries alone): the target leaves "
              f"{1e3 * left:.0f} ms for enginemount's own work, which takes "
              f"{1e3 * (best[k] - best[f'libraries of {k}']):.0f} ms now")
    if args.detail:
        for k in ("numpy, PyYAML, CasADi", "libraries of run without pydantic"):
            print(f"{k} = {best[k] / best['numpy']:.2f}")
    if args.against is not None:
        print(f"against {args.against}: check {best['check (against)']:.3f} s "
              f"({best['check (against)'] / best['numpy']:.2f}), run "
              f"{best['run (against)']:.3f} s ({best['run (against)'] / best['numpy']:.2f})")
    shutil.rmtree(out.parent, ignore_errors=True)


if __name__ == "__main__":
    main()
