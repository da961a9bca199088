"""Bounded inflation of a ROS 2 bag's compressed chunks and messages."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from hqcnbv.errors import MapError

__all__ = ["bounded_inflation"]


class _BoundedZstd:
    """The ``zstd`` module as ``rosbags`` uses it, with ``decompress`` stopping at a limit."""

    def __init__(self, module: Any, limit: int, src: str) -> None:
        self._module, self._limit, self._src = module, limit, src

    def __getattr__(self, name: str) -> Any:
        return getattr(self._module, name)

    def decompress(self, data: bytes, *args: Any, **kwargs: Any) -> bytes:
        return _inflate_zstd(self._module, data, self._limit, self._src)


def _too_large(limit: int, src: str) -> MapError:
    return MapError(f"a compressed message or chunk inflates to more than {limit} bytes "
                    "(Limits.max_record_bytes)", source=src, field="data")


def _inflate_zstd(module: Any, data: bytes, limit: int, src: str) -> bytes:
    """``data`` (one or more zstd frames) inflated, refused beyond ``limit`` bytes."""
    out = bytearray()
    while data:
        inflater = module.ZstdDecompressor()
        out += inflater.decompress(data, max_length=limit + 1 - len(out))
        if len(out) > limit:
            raise _too_large(limit, src)
        if not inflater.eof:
            if inflater.needs_input:
                raise MapError("malformed compressed message (truncated zstd frame)",
                               source=src, field="data")
            raise _too_large(limit, src)
        data = inflater.unused_data
    return bytes(out)


def _inflate_lz4(data: bytes, limit: int, src: str) -> bytes:
    from lz4.frame import LZ4FrameDecompressor

    inflater = LZ4FrameDecompressor()
    out = inflater.decompress(data, max_length=limit + 1)
    if len(out) > limit or not inflater.eof:
        raise _too_large(limit, src)
    return bytes(out)


@contextmanager
def bounded_inflation(limit: int, src: str) -> Iterator[None]:
    """Make ``rosbags`` inflate compressed chunks and messages at most to ``limit`` bytes:
    its decoders inflate in full and check the size afterwards, so a small bag could take
    gigabytes before its message is refused.

    Notes
    -----
    ``rosbags`` inflates a zstd or lz4 chunk (MCAP) or message (rosbag2's message mode) in full
    and checks its size afterwards, so a bag of a few KB could take gigabytes before its message
    is refused; inside this block it stops at ``limit`` instead.
    """
    import rosbags.rosbag2.reader as reader_mod
    import rosbags.rosbag2.storage_mcap as mcap_mod

    table = mcap_mod.DECOMPRESSORS
    saved = dict(table), reader_mod.zstd
    zstd = saved[1]
    table["zstd"] = lambda data, _size: _inflate_zstd(zstd, data, limit, src)
    table["lz4"] = lambda data, _size: _inflate_lz4(data, limit, src)
    reader_mod.zstd = _BoundedZstd(zstd, limit, src)  # type: ignore[assignment]
    try:
        yield
    finally:
        table.clear()
        table.update(saved[0])
        reader_mod.zstd = zstd
