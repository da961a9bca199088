"""Development never reads the held-out split: no benchmark names a held-out seed or scene."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from hqcnbv.experiments.splits import HELD_OUT_SEEDS

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
_GEN_REF = re.compile(r"gen:[a-z]+:(\d+)")
_NAMES = ("HELD_OUT_SEEDS", "heldout_scenes", "HELD_OUT_PER_KIND", "HELDOUT_ID")


def held_out_uses(text: str) -> list[str]:
    """What in a Python or YAML text names the held-out split: the held-out names, integers
    in :data:`HELD_OUT_SEEDS` and generated scene references with a held-out seed."""
    found = [m.group(0) for m in _GEN_REF.finditer(text) if int(m.group(1)) in HELD_OUT_SEEDS]
    found += [n for n in _NAMES if re.search(rf"\b{n}\b", text)]
    try:
        tree = ast.parse(text)
    except SyntaxError:  # YAML: integers as words
        found += [w for w in re.findall(r"\b\d[\d_]*\b", text)
                  if int(w.replace("_", "")) in HELD_OUT_SEEDS]
        return found
    found += [repr(node.value) for node in ast.walk(tree)
              if isinstance(node, ast.Constant) and type(node.value) is int
              and node.value in HELD_OUT_SEEDS]
    return found


def test_the_scan_finds_held_out_uses() -> None:
    assert held_out_uses("from hqcnbv.experiments.splits import HELD_OUT_SEEDS\n")
    assert held_out_uses("s = generate_scene('rooms', 1_000_001)\n")
    assert held_out_uses("scenes: [gen:maze:1000002]\n")
    assert not held_out_uses("s = generate_scene('rooms', 7)\nx = 'gen:maze:3'\n")


@pytest.mark.parametrize("path", sorted(p for p in BENCH.rglob("*")
                                        if p.suffix in (".py", ".yaml", ".yml")),
                         ids=lambda p: str(p.relative_to(BENCH)))
def test_no_benchmark_names_a_held_out_seed_or_scene(path: Path) -> None:
    assert held_out_uses(path.read_text(encoding="utf-8")) == []
