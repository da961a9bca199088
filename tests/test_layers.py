"""The package's layers: no import from a higher layer, no import cycle, no overlong module."""

from __future__ import annotations

from pathlib import Path

import pytest

import hqcnbv
from hqcnbv.testing.layers import (
    LAYERS,
    back_edges,
    import_cycles,
    layer_of,
    long_modules,
    main,
    read_package,
)

SRC = Path(hqcnbv.__file__).parents[1]


@pytest.fixture(scope="module")
def modules():  # type: ignore[no-untyped-def]
    return read_package(SRC)


def test_every_module_is_in_a_layer(modules) -> None:  # type: ignore[no-untyped-def]
    for name in modules:
        layer_of(name)


def test_no_back_edges(modules) -> None:  # type: ignore[no-untyped-def]
    assert back_edges(modules) == []


def test_no_import_cycles(modules) -> None:  # type: ignore[no-untyped-def]
    assert import_cycles(modules) == []


def test_long_modules_say_why(modules) -> None:  # type: ignore[no-untyped-def]
    assert [m.name for m in long_modules(modules) if not m.long_reason] == []


def _write(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = root / "hqcnbv" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


def test_checker_finds_back_edges_and_a_cycle(tmp_path: Path,
                                                                   capsys) -> None:  # type: ignore[no-untyped-def]
    root = _write(tmp_path, {
        "__init__.py": "",
        "world/__init__.py": "",
        "world/a.py": "from hqcnbv.world import b\n",
        "world/b.py": "def f():\n    from hqcnbv.world.a import x\n",
        "quantum/__init__.py": "",
        "quantum/q.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                         "    from hqcnbv.cli import main\n"
                         "from hqcnbv.planners import p  # a comment excuses nothing\n"),
        "planners/__init__.py": "",
        "planners/p.py": "from hqcnbv.loop.x import y\n",
        "loop/__init__.py": "",
        "loop/x.py": "",
        "cli/__init__.py": "",
        "cli/main.py": "",
    })
    mods = read_package(root)
    assert back_edges(mods) == [("hqcnbv.planners.p", "hqcnbv.loop.x", 1),
                                ("hqcnbv.quantum.q", "hqcnbv.planners.p", 4)]
    assert import_cycles(mods) == [["hqcnbv.world.a", "hqcnbv.world.b"]]
    assert main([str(root)]) == 1
    out = capsys.readouterr().out
    assert "back-edges: 2" in out and "import cycles: 1" in out


def test_layers_are_named_once() -> None:
    prefixes = [p for _, ps in LAYERS for p in ps]
    assert len(prefixes) == len(set(prefixes))


def test_the_public_face_resolves_its_names_from_their_homes() -> None:
    import subprocess
    import sys

    code = ("import sys, hqcnbv; assert 'hqcnbv.loop' not in sys.modules; "
            "from hqcnbv import explore, load_scene, make_planner, PLANNERS, Episode, "
            "ExplorationEnv; import hqcnbv.loop, hqcnbv.planners, hqcnbv.world.scene; "
            "assert explore is hqcnbv.loop.explore and Episode is hqcnbv.loop.Episode; "
            "assert make_planner is hqcnbv.planners.make_planner; "
            "assert load_scene is hqcnbv.world.scene.load_scene; "
            "assert set(hqcnbv.__all__) == {'__version__', *hqcnbv.EXPORTS} <= set(dir(hqcnbv))")
    subprocess.run([sys.executable, "-c", code], check=True)
    with pytest.raises(AttributeError, match="no_such_name"):
        hqcnbv.no_such_name  # noqa: B018
