"""Checkpoint folders: resumed runs give the same results; a block is reused only by a
run with the same inputs; blocks are written atomically; the folder appears with the
first block; an interrupted local run stops promptly and leaves loadable blocks."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from enginemount.errors import ProblemError
from enginemount.execution import checkpoint as ckpt
from enginemount.execution.checkpoint import Checkpoint, block_key, model_identity
from enginemount.execution.points import LocalExecutor, Task, run_points
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.models.sdof import SdofModel
from enginemount.plant.engine import table1_plant
from test_executors import assert_same, points

SPEEDS = np.linspace(3.0, 8.0, 130)          # two chunks


@pytest.fixture(scope="module")
def model():
    return build_model(table1_plant(5666.667), PaperFormulation())


def test_interrupted_run_resumes_from_checkpoint(model, tmp_path):
    """Blocks saved by a first run are loaded, missing ones computed: same results,
    whatever the executor of either run."""
    pts = points(model, SPEEDS)
    ref = run_points(model, pts, 1e-6)
    ck = tmp_path / "ck"
    first = run_points(model, pts, 1e-6, checkpoint=ck)
    files = Checkpoint(ck).files()
    assert len(files) == 2
    files[1].unlink()                      # as if interrupted during the second block
    with LocalExecutor(2, parent_lane=False) as ex:
        again = run_points(model, pts, 1e-6, checkpoint=ck, executor=ex)
    assert_same(ref, first)
    assert_same(ref, again)
    assert len(Checkpoint(ck).files()) == 2


class _Bar:
    def __init__(self):
        self.n = 0

    def update(self, k):
        self.n += k


def _settings(model):
    """(first model, second model, first run, second run) differing in one input each:
    the engine model for the accuracy (a sweep at 1e-6, then at 1e-8), the SDOF model
    (faster) for the others."""
    sdof, sdof_consistent = SdofModel.build(1.0, 0.4), SdofModel.build(1.0, 0.4, "consistent")
    return {
        "accuracy": (model, model, dict(accuracy=1e-6), dict(accuracy=1e-8)),
        "method": (sdof, sdof, dict(accuracy=1e-8), dict(accuracy=1e-8, method="gauss12")),
        "steps": (sdof, sdof, dict(accuracy=1e-8, steps=40), dict(accuracy=1e-8, steps=60)),
        "steps-or-automatic": (sdof, sdof, dict(accuracy=1e-8),
                               dict(accuracy=1e-8, steps=40)),
        "keep_monodromy": (sdof, sdof, dict(accuracy=1e-8, keep_monodromy=False),
                           dict(accuracy=1e-8, keep_monodromy=True)),
        "model": (sdof, sdof_consistent, dict(accuracy=1e-8), dict(accuracy=1e-8)),
    }


@pytest.mark.parametrize("changed", ["accuracy", "method", "steps", "steps-or-automatic",
                                     "keep_monodromy", "model"])
def test_a_block_of_another_run_is_never_reused(model, tmp_path, changed):
    """A checkpointed run, then one with a single input changed into the same folder:
    the second computes everything again (nothing loaded) and its results are those of
    a fresh run. The two fresh runs differ, so a key missing that input would fail."""
    m1, m2, first, second = _settings(model)[changed]
    if isinstance(m1, SdofModel):
        pts = [m1.values({"delta": d, "eps": 0.4}) for d in np.linspace(0.5, 1.5, 20)]
    else:
        pts = points(model, SPEEDS)
    first, second = Task(**first), Task(**second)
    fresh1, fresh2 = run_points(m1, pts, first), run_points(m2, pts, second)
    with pytest.raises(AssertionError):
        assert_same(fresh1, fresh2)
    ck = tmp_path / "ck"
    assert_same(fresh1, run_points(m1, pts, first, checkpoint=ck))
    blocks = len(Checkpoint(ck).files())
    bar = _Bar()
    again = run_points(m2, pts, second, checkpoint=ck, bar=bar)
    assert_same(fresh2, again)
    assert bar.n == len(pts)              # each point once: computed, none loaded
    assert len(Checkpoint(ck).files()) == 2 * blocks
    bar = _Bar()                          # the same run again: everything loaded
    assert_same(fresh2, run_points(m2, pts, second, checkpoint=ck, bar=bar))
    assert bar.n == len(pts) and len(Checkpoint(ck).files()) == 2 * blocks


def test_block_key_covers_every_input():
    v = np.array([[4.0, 1.0], [5.0, 1.0]])
    base = dict(values=v, accuracy=1e-6, steps=None, method="gauss16", keep_monodromy=False,
                identity="a" * 64)
    changes = [dict(values=v[:1]), dict(values=v + 1e-15 * v), dict(values=v.T.copy()),
               dict(values=v.reshape(1, 4)), dict(accuracy=1e-6 * (1 + 1e-15)),
               dict(steps=40), dict(method="gauss12"), dict(keep_monodromy=True),
               dict(identity="b" * 64)]
    keys = {block_key(**base)} | {block_key(**(base | c)) for c in changes}
    assert len(keys) == 1 + len(changes)
    assert block_key(**base) == block_key(**(base | dict(values=v.copy())))


def test_model_identity():
    paper = build_model(table1_plant(5666.667), PaperFormulation())
    again = build_model(table1_plant(8500.0), PaperFormulation())   # other defaults only
    consistent = build_model(table1_plant(5666.667), ConsistentFormulation())
    assert model_identity(paper) == model_identity(again)
    assert model_identity(paper) != model_identity(consistent)
    assert model_identity(SdofModel.build(1, 0)) != model_identity(
        SdofModel.build(1, 0, "consistent"))


def test_folder_appears_with_the_first_block(model, tmp_path):
    """A run failing before its first block leaves no folder (so the CLI names only
    checkpoints that exist); an empty run neither."""
    ck = tmp_path / "ck"
    bad = points(model, SPEEDS)
    bad[0] = bad[0].copy()
    bad[0][model.parameters.index("speed_hz")] = -1.0
    with pytest.raises(ProblemError):
        run_points(model, bad, 1e-6, checkpoint=ck)
    assert run_points(model, [], 1e-6, checkpoint=ck) == []
    assert not ck.exists() and Checkpoint(ck).files() == []


@pytest.mark.parametrize("fsync", [False, True])
def test_blocks_are_written_atomically(model, tmp_path, monkeypatch, fsync):
    pts = points(model, SPEEDS)
    ck = Checkpoint(tmp_path / "ck", fsync=fsync)

    def fail(src, dst):
        raise OSError("disk full")

    with monkeypatch.context() as mp:
        mp.setattr(ckpt.os, "replace", fail)
        with pytest.raises(OSError, match="disk full"):
            run_points(model, pts, 1e-6, checkpoint=ck)
    assert list(ck.folder.iterdir()) == []            # no block, no temporary file
    ref = run_points(model, pts, 1e-6, checkpoint=ck)
    assert [p.suffix for p in ck.folder.iterdir()] == [".npz", ".npz"]
    # a damaged block (not written by this code) is computed again, not trusted
    damaged = ck.files()[0]
    damaged.write_bytes(damaged.read_bytes()[:100])
    assert_same(ref, run_points(model, pts, 1e-6, checkpoint=ck))
    assert ck.load(damaged.stem, 65) is not None


SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    from enginemount.execution.points import LocalExecutor, Task, run_points
    from enginemount.models import PaperFormulation, build_model
    from enginemount.plant.engine import table1_plant

    model = build_model(table1_plant(8500.0), PaperFormulation())
    # two fast chunks, then 29 of several seconds each
    speeds = np.concatenate([np.linspace(3.0, 4.0, 130), np.linspace(0.01, 0.02, 1885)])
    pts = [model.values({"speed_hz": f}) for f in speeds]
    try:
        with LocalExecutor(2) as ex:        # {marker}
            run_points(model, pts, Task(1e-12, keep_monodromy=False), executor=ex,
                       checkpoint=sys.argv[1])
    except KeyboardInterrupt:
        sys.exit(130)
    sys.exit(0)
""")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="signals, /proc")
@pytest.mark.parametrize("target", ["parent", "group"])
def test_interrupt_stops_promptly_and_keeps_finished_blocks(tmp_path, target):
    """Ctrl-C during a long pool run, while both lanes compute chunks of several
    seconds: sent to the parent alone, or to the whole process group as a terminal
    does. The run ends within a second or two (queued chunks cancelled, running ones
    killed, not waited for), no worker is left behind, and every block saved loads."""
    marker = f"enginemount-interrupt-test-{os.getpid()}-{target}"
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.replace("{marker}", marker))
    ck = tmp_path / "ck"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen([sys.executable, str(script), str(ck), marker], env=env,
                            start_new_session=True, stderr=subprocess.PIPE)
    start = time.monotonic()
    try:
        deadline = start + 60
        while not Checkpoint(ck).files():
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no block saved within 60 s"
            time.sleep(0.05)
        time.sleep(1.0)                        # both lanes in slow chunks now
        t0 = time.monotonic()
        if target == "parent":
            proc.send_signal(signal.SIGINT)
        else:
            os.killpg(proc.pid, signal.SIGINT)
        code = proc.wait(timeout=10)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    print(f"first block after {t0 - start:.1f} s, stopped {elapsed:.2f} s after SIGINT")
    assert code == 130, proc.stderr.read().decode()
    assert elapsed < 2.5, f"took {elapsed:.1f} s to stop"
    files = Checkpoint(ck).files()
    assert 1 <= len(files) < 31                # 31 chunks of 65 points
    assert all(p.suffix == ".npz" for p in ck.iterdir())   # no temporary file left
    store = Checkpoint(ck)
    for p in files:
        assert store.load(p.stem, 65)
    time.sleep(0.5)
    assert not _processes_with(marker), "a worker outlived the run"


def _processes_with(marker: str) -> list[int]:
    found = []
    for d in Path("/proc").iterdir():
        try:
            if d.name.isdigit() and marker.encode() in (d / "cmdline").read_bytes():
                found.append(int(d.name))
        except OSError:
            pass
    return found
