"""The package's one YAML reader: safe (:class:`yaml.SafeLoader`, no Python object is ever
constructed), strict (duplicate keys are errors) and bounded (size, nesting, aliases).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from hqcnbv.errors import ConfigError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits
from hqcnbv.foundation.readers import read_input_bytes

__all__ = ["load_yaml_text", "load_yaml_file"]

_FLOAT_TAG = "tag:yaml.org,2002:float"
# The exponent forms YAML 1.1's float rule lacks: no decimal point, or an unsigned exponent.
_EXPONENT_FLOAT = re.compile(r"""^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+
                                 |[-+]?\.[0-9][0-9_]*[eE][-+]?[0-9]+)$""", re.X)


class _Refused(Exception):
    """A document breaks one of the loader's rules (not a syntax error)."""

    def __init__(self, message: str, field: str | None) -> None:
        super().__init__(message)
        self.message = message
        self.field = field


def _join(labels: list[str]) -> str:
    """``["obstacles", "[1]", "rect"]`` -> ``"obstacles[1].rect"`` (empty labels skipped)."""
    out = ""
    for label in filter(None, labels):
        out += label if label.startswith("[") or not out else f".{label}"
    return out


class _StrictLoader(yaml.SafeLoader):
    """``SafeLoader`` that tracks the key path and enforces the rules of the module."""

    def __init__(self, text: str, *, limits: Limits, prefix: str | None) -> None:
        super().__init__(text)
        self._limits = limits
        self._labels: list[str] = [prefix] if prefix else []
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        if isinstance(index, int):
            label = f"[{index}]"
        elif isinstance(index, ScalarNode):
            label = str(index.value)
        else:  # a key being composed, or the root
            label = ""
        line = self.peek_event().start_mark.line + 1
        if self.check_event(AliasEvent):
            self._aliases += 1
            if self._aliases > self._limits.max_yaml_aliases:
                raise _Refused(f"alias at line {line}: more than "
                               f"{self._limits.max_yaml_aliases} YAML aliases "
                               "(Limits.max_yaml_aliases; scene, map and option files need "
                               "none)", _join([*self._labels, label]) or None)
            return super().compose_node(parent, index)
        depth = self._depth + 1
        if depth > self._limits.max_yaml_depth:
            raise _Refused(f"nested {depth} levels deep, above the limit of "
                           f"{self._limits.max_yaml_depth} (Limits.max_yaml_depth)",
                           f"line {line}")
        self._labels.append(label)
        self._depth = depth
        try:
            node = super().compose_node(parent, index)
        finally:
            self._labels.pop()
            self._depth = depth - 1
        if isinstance(node, MappingNode):
            self._check_duplicates(node, label)
        return node

    def _check_duplicates(self, node: MappingNode, label: str) -> None:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if not isinstance(key_node, ScalarNode):
                continue
            key = self.construct_object(key_node)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
            except TypeError:  # unhashable: the constructor reports it
                continue
            if first is not None:
                where = f"line {line}" if first == line else f"lines {first} and {line}"
                raise _Refused(f"duplicate key {key_node.value!r} ({where})",
                               _join([*self._labels, label, str(key_node.value)]))
            seen[key] = line


    def construct_yaml_int(self, node: ScalarNode) -> int:
        """An integer, refused beyond :data:`_MAX_INT_CHARS` characters (Python would raise
        ``ValueError`` beyond 4,300 digits, and no option needs a tenth of that)."""
        if len(node.value) > _MAX_INT_CHARS:
            raise _Refused(f"an integer of {len(node.value)} characters at line "
                           f"{node.start_mark.line + 1} (at most {_MAX_INT_CHARS} are read)",
                           _join(self._labels) or None)
        return int(super().construct_yaml_int(node))


_MAX_INT_CHARS = 100
_StrictLoader.add_implicit_resolver(_FLOAT_TAG, _EXPONENT_FLOAT, list("-+0123456789."))
_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)


def _expanded_size(root: Node, limit: int) -> int:
    """Node count of ``root`` with every alias expanded, counting stops above ``limit``."""
    memo: dict[int, int] = {}

    def size(node: Node) -> int:
        got = memo.get(id(node))
        if got is not None:
            return got
        total = 1
        if isinstance(node, SequenceNode):
            children: list[Node] = list(node.value)
        elif isinstance(node, MappingNode):
            children = [n for pair in node.value for n in pair]
        else:
            children = []
        for child in children:
            total += size(child)
            if total > limit:
                break
        memo[id(node)] = total
        return total

    return size(root)


def load_yaml_text(text: str, *, source: str, field: str | None = None,
                   limits: Limits | None = None,
                   error: type[ConfigError] = ConfigError) -> Any:
    """Parse one YAML document by the rules of this module.

    Parameters
    ----------
    text : str
        The document.
    source : str
        What to name in errors: the file, or the option (``"--option"``).
    field : str, optional
        Key path prefix in errors, e.g. the option's name for ``--option KEY=VALUE``.
    limits : Limits, optional
        Size, alias and depth limits (default :data:`DEFAULT_LIMITS`).
    error : type of ConfigError
        The error class to raise (e.g. :class:`~hqcnbv.errors.SceneError`).

    Returns
    -------
    Any
        The document's value (``None`` for an empty document).

    Raises
    ------
    ConfigError
        Of class ``error``: malformed YAML (with its line), a duplicate key (with its key
        path), an alias, too deep a nesting or too large a text.

    Notes
    -----
    The rules:

    - **Duplicate keys are errors**, named by their key path (``obstacles[1].rect``) and both
      lines, instead of the last value silently winning.
    - **Aliases are refused** (``Limits.max_yaml_aliases``, default 0): scene, map and option
      files need none, and aliases are how a few hundred bytes expand into gigabytes ("billion
      laughs"). Anchors alone are harmless and allowed. With the limit raised, a document whose
      alias-expanded node count exceeds ``Limits.max_file_bytes`` is refused as well.
    - **Nesting is bounded** (``Limits.max_yaml_depth``), so the recursive parser never hits
      Python's recursion limit.
    - **Size is bounded** (``Limits.max_file_bytes``), checked before reading or parsing.
    - **Numbers in exponent form are floats**, as in YAML 1.2: ``1e9``, ``1E-3``, ``.5``,
      ``-2.5e+3`` and ``1.5e9`` (YAML 1.1, hence plain PyYAML, reads the first and the last as
      strings). Everything YAML 1.1 reads as a float still is (``.inf``, ``.nan``, ``1_000.5``).

    Errors are one :class:`~hqcnbv.errors.ConfigError` (or the subclass given as ``error``)
    naming the source and, where it applies, the key path or line.

    Examples
    --------
    >>> load_yaml_text("size: [1e9, .5]", source="s.yaml")
    {'size': [1000000000.0, 0.5]}
    >>> load_yaml_text("a: 1\\na: 2\\n", source="s.yaml")
    Traceback (most recent call last):
    ...
    hqcnbv.errors.ConfigError: s.yaml: a: duplicate key 'a' (lines 1 and 2)
    """
    lim = DEFAULT_LIMITS if limits is None else limits
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > lim.max_file_bytes:
        raise error(f"{size} bytes of YAML, above the limit of {lim.max_file_bytes} bytes "
                    "(Limits.max_file_bytes)", source=source, field=field)
    loader = _StrictLoader(text, limits=lim, prefix=field)
    try:
        node = loader.get_single_node()
        if node is not None and lim.max_yaml_aliases > 0:
            n = _expanded_size(node, lim.max_file_bytes)
            if n > lim.max_file_bytes:
                raise _Refused(f"aliases expand the document to more than {lim.max_file_bytes}"
                               " nodes (Limits.max_file_bytes)", field)
        return None if node is None else loader.construct_document(node)
    except _Refused as exc:
        raise error(exc.message, source=source, field=exc.field) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        if field and where:
            where = f"{field}: {where}"
        raise error(f"malformed YAML ({getattr(exc, 'problem', None) or exc})",
                    source=source, field=where or field) from None
    except RecursionError:
        raise error("nested too deeply for the YAML parser (lower Limits.max_yaml_depth)",
                    source=source, field=field) from None
    finally:
        loader.dispose()


def load_yaml_file(path: str | Path, *, limits: Limits | None = None,
                   error: type[ConfigError] = ConfigError) -> Any:
    """Read and parse a YAML file by the rules of :func:`load_yaml_text`.

    The size is checked (``Limits.max_file_bytes``) before the file is read.

    Parameters
    ----------
    path : str or Path
        The file; errors name it as given.
    limits : Limits, optional
        Default :data:`DEFAULT_LIMITS`.
    error : type of ConfigError
        The error class to raise.

    Raises
    ------
    ConfigError
        Of class ``error``: unreadable, not UTF-8, too large, or any error of
        :func:`load_yaml_text`.
    """
    lim = DEFAULT_LIMITS if limits is None else limits
    src = str(path)
    raw = read_input_bytes(path, max_bytes=lim.max_file_bytes, what="Limits.max_file_bytes",
                           error=error)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error("not a UTF-8 text file", source=src) from None
    return load_yaml_text(text, source=src, limits=lim, error=error)
