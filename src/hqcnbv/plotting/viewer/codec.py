"""Compact text encoding of integer grids for the browser viewer: run-length pairs as LEB128
varints, then base64.
"""

from __future__ import annotations

import base64

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import ConfigError

__all__ = ["encode_runs", "decode_runs", "runs_of"]


def runs_of(values: NDArray[np.integer]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The run-length form of a 1-D array: ``(run_values, run_lengths)``.

    Examples
    --------
    >>> v, n = runs_of(np.array([3, 3, 0, 0, 0, 7]))
    >>> v.tolist(), n.tolist()
    ([3, 0, 7], [2, 3, 1])
    """
    flat = np.asarray(values).ravel()
    if flat.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty
    starts = np.flatnonzero(np.r_[True, flat[1:] != flat[:-1]])
    lengths = np.diff(np.r_[starts, flat.size])
    return flat[starts].astype(np.int64), lengths.astype(np.int64)


def _varints(numbers: NDArray[np.int64]) -> bytes:
    """Unsigned LEB128 encoding of non-negative integers, vectorised over 7-bit groups."""
    if numbers.size == 0:
        return b""
    nums = numbers.astype(np.uint64)
    n_bytes = np.ones(nums.size, dtype=np.int64)
    rest = nums >> np.uint64(7)
    while np.any(rest):
        n_bytes += rest > 0
        rest >>= np.uint64(7)
    width = int(n_bytes.max())
    shifts = (np.arange(width, dtype=np.uint64) * np.uint64(7))[None, :]
    groups = ((nums[:, None] >> shifts) & np.uint64(0x7F)).astype(np.uint8)
    k = np.arange(width)[None, :]
    groups[k < n_bytes[:, None] - 1] |= 0x80
    return groups[k < n_bytes[:, None]].tobytes()


def encode_runs(values: NDArray[np.integer]) -> str:
    """Base64 text of the run-length varint form of ``values`` (flattened row-major).

    Parameters
    ----------
    values : ndarray of non-negative int
        Any shape; the decoder needs the cell count to check the result.

    Raises
    ------
    ConfigError
        A value is negative.

    Notes
    -----
    A grid of small non-negative integers (a view number per cell, a map code per cell) is
    flattened row-major and written as ``value, run_length, value, run_length, ...``; every number
    is an unsigned LEB128 varint (7 bits per byte, the high bit set on every byte but the last).
    The viewer's JavaScript decodes it with the same rules (``decodeRuns`` in ``viewer-data.js``).

    Maps revealed by a camera are made of large connected patches that became known at the same
    view, so runs are long: the 160 x 160 grid of S4 after 60 views takes a few kilobytes where
    one byte per cell would take 25.6 kB per grid.
    """
    v, n = runs_of(values)
    if v.size and int(v.min()) < 0:
        raise ConfigError(f"must be non-negative integers, got {int(v.min())}",
                          field="values")
    pairs = np.empty(2 * v.size, dtype=np.int64)
    pairs[0::2], pairs[1::2] = v, n
    return base64.b64encode(_varints(pairs)).decode("ascii")


def decode_runs(text: str, size: int) -> NDArray[np.int64]:
    """Inverse of :func:`encode_runs`: the flat array of ``size`` values.

    Raises
    ------
    ConfigError
        The text is not valid base64, a varint is cut off, or the runs do not add up to
        ``size`` cells.
    """
    try:
        raw = base64.b64decode(text.encode("ascii"), validate=True)
    except (ValueError, UnicodeEncodeError):
        raise ConfigError("not valid base64", field="runs") from None
    numbers: list[int] = []
    acc, shift = 0, 0
    for byte in raw:
        acc |= (byte & 0x7F) << shift
        shift += 7
        if not byte & 0x80:
            numbers.append(acc)
            acc, shift = 0, 0
    if shift or len(numbers) % 2:
        raise ConfigError("truncated run-length data", field="runs")
    values, lengths = numbers[0::2], numbers[1::2]
    if sum(lengths) != size:
        raise ConfigError(f"runs cover {sum(lengths)} cells, expected {size}", field="runs")
    return np.repeat(np.asarray(values, dtype=np.int64), np.asarray(lengths, dtype=np.int64))
