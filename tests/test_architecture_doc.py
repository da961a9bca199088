"""The examples of docs/architecture.md run as written (each in a fresh namespace)."""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

import pytest

from hqcnbv.planners import PLANNERS
from hqcnbv.quantum.engines import ENGINES
from hqcnbv.quantum.optimizers import OPTIMIZERS

DOC = Path(__file__).parents[1] / "docs" / "architecture.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
ADDED = {"spin": PLANNERS, "counting": ENGINES, "random-search": OPTIMIZERS}


def test_the_doc_has_the_three_examples() -> None:
    assert len(BLOCKS) >= 3
    for name in ADDED:
        assert any(f'register("{name}"' in b for b in BLOCKS), name


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_example_runs(index: int) -> None:
    try:
        module = types.ModuleType(f"architecture_example_{index}")
        sys.modules[module.__name__] = module  # dataclasses look their module up
        code = compile(BLOCKS[index], f"{DOC.name}[{index}]", "exec", dont_inherit=True)
        exec(code, module.__dict__)
    finally:
        sys.modules.pop(f"architecture_example_{index}", None)
        for name, registry in ADDED.items():
            registry.unregister(name)
