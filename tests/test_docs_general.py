"""docs/general-systems.md runs (issue 27, item 7): its python blocks, in order, in one
namespace, each checking its numbers against an independent reference."""

from __future__ import annotations

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "general-systems.md"


def blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_chapter_has_its_examples():
    text = DOC.read_text()
    for heading in ("Mathieu", "Meissner", "chain", "Combination resonance"):
        assert heading in text
    assert len(blocks()) >= 8


def test_every_block_of_the_chapter_runs_and_checks():
    namespace: dict = {}
    for i, code in enumerate(blocks()):
        assert "assert" in code, f"block {i} checks nothing"
        exec(compile(code, f"{DOC.name}[block {i}]", "exec"), namespace)   # noqa: S102
