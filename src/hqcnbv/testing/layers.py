"""The package's layers, its import graph, and the checks that keep them apart:
``python -m hqcnbv.testing.layers [SRC_DIR]`` reports module sizes, import cycles and
back-edges (imports from a lower layer into a higher one), reading the source as text so that
it also runs on an old checkout.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "LAYERS",
    "MAX_MODULE_LINES",
    "Module",
    "read_package",
    "layer_of",
    "back_edges",
    "import_cycles",
    "long_modules",
    "main",
]

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundation", ("hqcnbv.errors", "hqcnbv.foundation")),
    ("world", ("hqcnbv.world",)),
    ("sensor, motion", ("hqcnbv.sensor", "hqcnbv.motion")),
    ("quantum", ("hqcnbv.quantum",)),
    ("planners", ("hqcnbv.planners",)),
    ("loop", ("hqcnbv.loop",)),
    ("testing", ("hqcnbv.testing",)),
    ("experiments", ("hqcnbv.experiments",)),
    ("plotting", ("hqcnbv.plotting",)),
    ("envs", ("hqcnbv.envs", "hqcnbv.ros")),
    ("cli", ("hqcnbv.cli",)),
    ("public face", ("hqcnbv",)),
)
"""Layers bottom up: name and the module prefixes in it. A module may import its own layer and
the layers below."""

MAX_MODULE_LINES = 400
"""Modules longer than this need a reason at their top (a line ``Longer than 400 lines: ...``)."""


@dataclass(frozen=True)
class Module:
    """One module of the package as read from its source.

    Attributes
    ----------
    name : str
        Dotted name (a package is its ``__init__``).
    path : Path
    lines : int
        Number of lines.
    imports : tuple of (str, int)
        Every ``hqcnbv`` module it imports, lazily or not (``if TYPE_CHECKING:`` blocks
        excepted), with the line of the import.
    long_reason : bool
        Its docstring says why it is longer than :data:`MAX_MODULE_LINES`.
    """

    name: str
    path: Path
    lines: int
    imports: tuple[tuple[str, int], ...]
    long_reason: bool


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.id if isinstance(test, ast.Name) else (
                test.attr if isinstance(test, ast.Attribute) else "")
            if name == "TYPE_CHECKING":
                for sub in node.body:
                    for inner in ast.walk(sub):
                        if hasattr(inner, "lineno"):
                            lines.add(inner.lineno)
    return lines


def _targets(node: ast.Import | ast.ImportFrom, name: str, is_package: bool,
             known: set[str]) -> list[str]:
    """The ``hqcnbv`` modules an import statement loads (``from pkg import mod`` -> pkg.mod)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == "hqcnbv"]
    base = node.module or ""
    if node.level:
        pkg = name.split(".") if is_package else name.split(".")[:-1]
        pkg = pkg[:len(pkg) - node.level + 1]
        base = ".".join([*pkg, base] if base else pkg)
    if base.split(".")[0] != "hqcnbv":
        return []
    out = []
    for a in node.names:
        sub = f"{base}.{a.name}"
        out.append(sub if sub in known else base)
    return out


def read_package(src: str | Path) -> dict[str, Module]:
    """Every module of the ``hqcnbv`` package under ``src`` (the folder holding ``hqcnbv/``)."""
    root = Path(src)
    paths = sorted((root / "hqcnbv").rglob("*.py"))
    known = {_module_name(p, root) for p in paths}
    out: dict[str, Module] = {}
    for p in paths:
        name = _module_name(p, root)
        text = p.read_text(encoding="utf-8")
        tree = ast.parse(text)
        src_lines = text.splitlines()
        skip = _type_checking_lines(tree)
        imports: list[tuple[str, int]] = []
        for node in ast.walk(tree):
            if not isinstance(node, ast.Import | ast.ImportFrom) or node.lineno in skip:
                continue
            for t in _targets(node, name, p.name == "__init__.py", known):
                if t != name:
                    imports.append((t, node.lineno))
        doc = ast.get_docstring(tree) or ""
        out[name] = Module(name, p, len(src_lines), tuple(sorted(set(imports))),
                           f"longer than {MAX_MODULE_LINES} lines" in doc.lower())
    return out


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the layer holding ``module`` (the longest matching prefix;
    the prefix ``hqcnbv``, the package's own ``__init__``, matches only itself)."""
    best, best_len = -1, -1
    for i, (_name, prefixes) in enumerate(LAYERS):
        for pre in prefixes:
            below = module.startswith(pre + ".") and pre != "hqcnbv"
            if (module == pre or below) and len(pre) > best_len:
                best, best_len = i, len(pre)
    if best < 0:
        raise KeyError(f"module {module!r} is in no layer of hqcnbv.testing.layers.LAYERS")
    return best


def back_edges(modules: Mapping[str, Module]) -> list[tuple[str, str, int]]:
    """Imports from a higher layer's module: ``(importer, imported, line)``."""
    out = []
    for m in modules.values():
        for target, line in m.imports:
            if target in modules and layer_of(target) > layer_of(m.name):
                out.append((m.name, target, line))
    return sorted(out)


def import_cycles(modules: Mapping[str, Module]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    graph = {n: sorted({t for t, _ in m.imports if t in modules}) for n, m in modules.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(graph[start]))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, it = work[-1]
            nxt = next(it, None)
            if nxt is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == node:
                            break
                    if len(comp) > 1:
                        found.append(sorted(comp))
            elif nxt not in index:
                index[nxt] = low[nxt] = counter
                counter += 1
                stack.append(nxt)
                on_stack.add(nxt)
                work.append((nxt, iter(graph[nxt])))
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
    return sorted(found)


def long_modules(modules: Mapping[str, Module]) -> list[Module]:
    """Modules over :data:`MAX_MODULE_LINES` lines, longest first."""
    return sorted((m for m in modules.values() if m.lines > MAX_MODULE_LINES),
                  key=lambda m: -m.lines)


def _report(modules: Mapping[str, Module]) -> Iterable[str]:
    sizes = sorted(m.lines for m in modules.values())
    yield (f"modules: {len(sizes)}, lines: {sum(sizes)}, median {sizes[len(sizes) // 2]}, "
           f"largest {sizes[-1]}")
    longs = long_modules(modules)
    yield f"over {MAX_MODULE_LINES} lines: {len(longs)}"
    for m in longs:
        yield f"  {m.lines:5d}  {m.name}{'  (reason given)' if m.long_reason else ''}"
    cycles = import_cycles(modules)
    yield f"import cycles: {len(cycles)}"
    for c in cycles:
        yield "  " + " <-> ".join(c)
    edges = back_edges(modules)
    yield f"back-edges: {len(edges)}"
    for a, b, line in edges:
        yield f"  {a}:{line} -> {b}  ({LAYERS[layer_of(a)][0]} imports {LAYERS[layer_of(b)][0]})"


def main(argv: Sequence[str] | None = None) -> int:
    """Print the report for a source folder; exit 1 if there are cycles or back-edges."""
    parser = argparse.ArgumentParser(prog="python -m hqcnbv.testing.layers",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("src", nargs="?", default=str(Path(__file__).parents[2]),
                        help="the folder holding hqcnbv/ (default: this installation's)")
    args = parser.parse_args(argv)
    modules = read_package(args.src)
    for line in _report(modules):
        sys.stdout.write(line + "\n")
    return 1 if import_cycles(modules) or back_edges(modules) else 0


if __name__ == "__main__":
    raise SystemExit(main())
