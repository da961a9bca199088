"""The commands' rich consoles: user text (paths, scene and study names) is printed as text,
never read as rich markup (``out[/]`` would raise ``MarkupError``), emoji codes or
highlighting; where a rich format string needs markup (a progress bar's column), the user's
part goes through :func:`escape`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["plain_console", "escape"]


def plain_console(*, stderr: bool = False) -> Any:
    """A :class:`rich.console.Console` that prints strings as they are (no markup, emoji or
    highlighting, and a long path is not wrapped: it stays copyable)."""
    from rich.console import Console

    return Console(stderr=stderr, markup=False, emoji=False, highlight=False, soft_wrap=True)


def escape(text: str) -> str:
    """``text`` with its rich markup escaped, to be printed as it is inside markup."""
    from rich.markup import escape as rich_escape

    return rich_escape(text)
