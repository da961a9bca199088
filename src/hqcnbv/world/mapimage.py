"""Occupancy map images: PGM (``P5`` binary, 8 or 16 bit big-endian, and ``P2`` ASCII) parsed
here, any other format through Pillow, the pixel count checked against
``Limits.max_image_pixels`` from the header before any pixel is decoded.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hqcnbv.errors import MapError
from hqcnbv.foundation.limits import DEFAULT_LIMITS, Limits

__all__ = ["read_pgm", "read_image"]

_WS = b" \t\r\n\v\f"
_HEADER_BYTES = 1 << 16  # the most a PGM header (comments included) may take
_P2_BYTES_PER_PIXEL = 16  # the most ASCII pixel data may take per pixel, plus _HEADER_BYTES


def _header_tokens(data: bytes, pos: int, n: int, src: str) -> tuple[list[bytes], int]:
    """Read ``n`` whitespace-separated header tokens from ``pos``, skipping ``#`` comments."""
    tokens: list[bytes] = []
    size = len(data)
    while len(tokens) < n:
        while pos < size and data[pos] in _WS:
            pos += 1
        if pos >= size:
            raise MapError("truncated header (expected width, height and maxval)",
                           source=src, field="header")
        if data[pos] == ord("#"):
            while pos < size and data[pos] not in b"\r\n":
                pos += 1
            continue
        start = pos
        while pos < size and data[pos] not in _WS and data[pos] != ord("#"):
            pos += 1
        tokens.append(data[start:pos])
    return tokens, pos


def _header_int(tok: bytes, what: str, src: str, lo: int, hi: int) -> int:
    if not tok.isdigit():
        raise MapError(f"{what} must be a decimal integer, got {tok[:20]!r}", source=src,
                       field="header")
    v = int(tok)
    if not lo <= v <= hi:
        raise MapError(f"{what} must be in [{lo}, {hi}], got {v}", source=src, field="header")
    return v


def _check_pixels(width: int, height: int, src: str, limits: Limits | None) -> None:
    lim = DEFAULT_LIMITS if limits is None else limits
    if width * height > lim.max_image_pixels:
        raise MapError(f"{width} x {height} = {width * height} pixels, above the limit of "
                       f"{lim.max_image_pixels} pixels (Limits.max_image_pixels)", source=src,
                       field="header")


def read_pgm(path: str | Path, *,
             limits: Limits | None = None) -> tuple[NDArray[np.int64], int]:
    """Parse a PGM image (``P5`` binary, 8 or 16 bit big-endian, or ``P2`` ASCII).

    The header is read first and the pixel count checked against
    ``Limits.max_image_pixels`` before the pixel data is read.

    Parameters
    ----------
    path : str or Path
        The ``.pgm`` file.
    limits : Limits, optional
        Default :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.

    Returns
    -------
    pixels : ndarray of int64, shape (height, width)
        Pixel values as stored, row 0 at the **top** (image order).
    maxval : int
        The image's maximum value (1..65535).

    Raises
    ------
    MapError
        Naming the file and ``header`` or ``pixels``.
    """
    src = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(_HEADER_BYTES)
            magic = data[:2]
            if magic not in (b"P2", b"P5") or (len(data) > 2 and data[2] not in _WS + b"#"):
                raise MapError(f"not a PGM image (magic {data[:2]!r}, expected b'P2' or "
                               "b'P5')", source=src, field="header")
            try:
                tokens, pos = _header_tokens(data, 2, 3, src)
            except MapError:
                if len(data) < _HEADER_BYTES:
                    raise
                raise MapError(f"header longer than {_HEADER_BYTES} bytes", source=src,
                               field="header") from None
            width = _header_int(tokens[0], "width", src, 1, 1 << 20)
            height = _header_int(tokens[1], "height", src, 1, 1 << 20)
            maxval = _header_int(tokens[2], "maxval", src, 1, 65535)
            _check_pixels(width, height, src, limits)
            n = width * height
            if magic == b"P5":
                if pos >= len(data):
                    raise MapError("no pixel data after the header", source=src,
                                   field="pixels")
                bps = 1 if maxval < 256 else 2
                # exactly one whitespace byte separates maxval from the raster
                fh.seek(pos + 1)
                raster = fh.read(n * bps)
            else:
                cap = _P2_BYTES_PER_PIXEL * n + _HEADER_BYTES
                fh.seek(pos)
                body = fh.read(cap + 1)
    except OSError as exc:
        raise MapError(f"cannot read: {exc.strerror or exc}", source=src) from None
    if magic == b"P5":
        if len(raster) < n * bps:
            raise MapError(f"truncated pixel data: expected {n * bps} bytes for "
                           f"{width} x {height} pixels, got {len(raster)}", source=src,
                           field="pixels")
        dtype = np.uint8 if bps == 1 else np.dtype(">u2")
        values = np.frombuffer(raster, dtype=dtype).astype(np.int64)
    else:
        if len(body) > cap:
            raise MapError(f"more than {cap} bytes of ASCII pixel data for {width} x {height} "
                           "pixels", source=src, field="pixels")
        try:
            text = body.decode("ascii")
        except UnicodeDecodeError:
            raise MapError("non-ASCII bytes in a P2 (ASCII) image", source=src,
                           field="pixels") from None
        words = re.sub(r"#[^\r\n]*", " ", text).split()
        if len(words) != n:
            raise MapError(f"expected {n} pixel values for {width} x {height} pixels, "
                           f"got {len(words)}", source=src, field="pixels")
        bad = next((w for w in words if not w.isdigit()), None)
        if bad is not None:
            raise MapError(f"pixel value {bad[:20]!r} is not a non-negative integer",
                           source=src, field="pixels")
        values = np.array([int(w) for w in words], dtype=np.int64)
    if values.size and int(values.max()) > maxval:
        raise MapError(f"pixel value {int(values.max())} exceeds maxval {maxval}",
                       source=src, field="pixels")
    return values.reshape(height, width), maxval


def _read_pillow(path: Path, limits: Limits | None
                 ) -> tuple[NDArray[np.int64], int, NDArray[np.bool_] | None]:
    """Non-PGM images via Pillow: channel average (as ``map_server``), alpha < 255 mask.

    The size comes from the header Pillow reads on opening; it is checked before decoding.
    """
    from PIL import Image, UnidentifiedImageError

    src = str(path)
    try:
        with Image.open(path) as im:
            _check_pixels(im.width, im.height, src, limits)
            im.load()
            has_alpha = im.mode in ("RGBA", "LA", "PA") or (
                im.mode == "P" and "transparency" in im.info)
            if im.mode in ("I;16", "I;16B", "I;16L", "I"):
                arr = np.asarray(im, dtype=np.int64)
                return arr, (65535 if im.mode.startswith("I;16") else int(arr.max() or 1)), None
            rgba = np.asarray(im.convert("RGBA" if has_alpha else "RGB"), dtype=np.int64)
    except UnidentifiedImageError:
        raise MapError("not a readable image (expected PGM P2/P5 or a format Pillow reads)",
                       source=src, field="header") from None
    except Image.DecompressionBombError as exc:
        raise MapError(_bomb_message(str(exc), limits), source=src, field="header") from None
    except OSError as exc:
        raise MapError(f"cannot read: {exc.strerror or exc}", source=src) from None
    avg = np.round(rgba[..., :3].mean(axis=2)).astype(np.int64)
    alpha = (rgba[..., 3] < 255) if has_alpha else None
    return avg, 255, alpha


def _bomb_message(pillow: str, limits: Limits | None) -> str:
    """Pillow's refusal of a huge image (raised while opening, before our own check), said
    in the terms of our limit."""
    from PIL import Image

    lim = DEFAULT_LIMITS if limits is None else limits
    found = re.search(r"\((\d+) pixels\)", pillow)
    size = f"{found.group(1)} pixels" if found else "an image"
    msg = f"{size}, above the limit of {lim.max_image_pixels} pixels (Limits.max_image_pixels)"
    ceiling = 2 * (Image.MAX_IMAGE_PIXELS or 0)
    if lim.max_image_pixels > ceiling:
        msg += f"; Pillow refuses more than {ceiling} (raise PIL.Image.MAX_IMAGE_PIXELS too)"
    return msg


def read_image(path: str | Path, *, limits: Limits | None = None
               ) -> tuple[NDArray[np.int64], int, NDArray[np.bool_] | None]:
    """Read a map image: PGM by :func:`read_pgm`, anything else through Pillow.

    Parameters
    ----------
    path : str or Path
        The image file.
    limits : Limits, optional
        Default :data:`~hqcnbv.foundation.limits.DEFAULT_LIMITS`.

    Returns
    -------
    pixels : ndarray of int64, shape (height, width)
        Pixel values (Pillow: the colour channels' average), row 0 at the **top**.
    maxval : int
        The largest possible pixel value.
    transparent : ndarray of bool or None
        Pixels whose alpha is below 255, for images with an alpha channel.

    Raises
    ------
    MapError
        Naming the file and ``header`` or ``pixels``.

    Notes
    -----
    Pillow's colour channels are averaged as ``map_server`` does; the size comes from the header
    Pillow reads on opening and is checked before decoding. Pillow's own refusal of a
    decompression bomb is reported in the same terms.
    """
    src = str(path)
    try:
        with open(path, "rb") as fh:
            magic = fh.read(2)
    except OSError as exc:
        raise MapError(f"cannot read: {exc.strerror or exc}", source=src) from None
    if magic in (b"P2", b"P5"):
        pixels, maxval = read_pgm(path, limits=limits)
        return pixels, maxval, None
    return _read_pillow(Path(path), limits)
