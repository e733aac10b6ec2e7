"""The rooms label image as a 16-bit grayscale PNG, written and read without OpenCV.

A label image is a 2-D array ``(rows, cols)`` of space labels (0 = not free space, else the
``label`` of a space). It is stored as one IDAT chunk with PNG filter 0 ("none") on every
row, so :func:`png16_pixel` can read one pixel by decompressing only the rows up to it,
with the standard library alone (``cogmap ask`` at a pixel). Encoding and full decoding
need numpy, imported when called.

Obstacles (pixels a space's label covers that nobody walks through: furniture, a pillar)
ride in the top bit of each value (:data:`OBSTACLE_BIT`) when a ``tEXt`` chunk says so
(:data:`OBSTACLE_KEY`); an image without it (written before, or a plan with none) has no
obstacles and its values are the labels as they are.
"""

from __future__ import annotations

import struct
import zlib
from typing import Any

def _chunk(tag: bytes, data: bytes) -> bytes:
    """One PNG chunk: big-endian length, tag, data, CRC-32 of tag and data."""
    return struct.pack(">I", len(data)) + tag + data + \
        struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)


#: the value bit that marks an obstacle pixel, and the tEXt keyword saying the image uses it
OBSTACLE_BIT = 0x8000
OBSTACLE_KEY = b"cogmap-obstacles"


def encode_labels_png(labels: Any, obstacles: Any = None, level: int = 3) -> bytes:
    """A label array (rows, cols) of non-negative ints < 65536 as 16-bit grayscale PNG
    bytes (filter 0 on every row, so :func:`png16_pixel` can seek a row cheaply);
    ``obstacles`` (bool, the same shape, or None) marked by :data:`OBSTACLE_BIT` on the
    labelled pixels, which then must lie under it."""
    import numpy as np

    a = np.asarray(labels)
    if a.ndim != 2:
        raise ValueError(f"labels must be 2-D, got shape {a.shape}")
    if a.size and (int(a.min()) < 0 or int(a.max()) > 0xFFFF):
        raise ValueError("labels must lie in 0..65535 to fit a 16-bit PNG")
    text = b""
    if obstacles is not None:
        ob = np.asarray(obstacles, bool)
        if ob.shape != a.shape:
            raise ValueError(f"obstacles must have the labels' shape {a.shape}, got {ob.shape}")
        if a.size and int(a.max()) >= OBSTACLE_BIT:
            raise ValueError(f"labels must lie under {OBSTACLE_BIT} to carry obstacles")
        a = np.where(ob & (a > 0), a | OBSTACLE_BIT, a)
        text = _chunk(b"tEXt", OBSTACLE_KEY + b"\x00top bit")
    h, w = a.shape
    comp = zlib.compressobj(level)
    parts = []
    step = max(1, (1 << 22) // max(1, 2 * w))  # about 4 MB of rows at a time
    zero = np.zeros((1, 1), np.uint8)
    for r0 in range(0, h, step):
        block = a[r0:r0 + step].astype(">u2").view(np.uint8).reshape(-1, 2 * w)
        rows = np.hstack([np.repeat(zero, block.shape[0], axis=0), block])
        parts.append(comp.compress(rows.tobytes()))
    parts.append(comp.flush())
    ihdr = struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + text + \
        _chunk(b"IDAT", b"".join(parts)) + _chunk(b"IEND", b"")


def _marks_obstacles(data: bytes) -> bool:
    """Does the image carry obstacles in its top bit (its tEXt chunk says so)?"""
    pos = 8
    while pos + 8 <= len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag = data[pos + 4:pos + 8]
        if tag == b"tEXt" and data[pos + 8:pos + 8 + n].split(b"\x00", 1)[0] == OBSTACLE_KEY:
            return True
        if tag == b"IDAT":
            return False       # text chunks come before the image data
        pos += 12 + n
    return False


def png_size(data: bytes) -> tuple[int, int]:
    """``(width, height)`` of PNG bytes."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        raise ValueError("not a PNG image")
    return struct.unpack(">II", data[16:24])


def _idat(data: bytes) -> tuple[int, int, int, int, bytes]:
    """``(width, height, bit depth, colour type, the IDAT chunks' data joined)``."""
    w, h = png_size(data)
    depth, ctype = data[24], data[25]
    pos, parts = 8, []
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        tag = data[pos + 4:pos + 8]
        if tag == b"IDAT":
            parts.append(data[pos + 8:pos + 8 + n])
        pos += 12 + n
    return w, h, depth, ctype, b"".join(parts)


def png16_pixel(data: bytes, col: int, row: int) -> int | None:
    """One pixel of a 16-bit grayscale PNG written by :func:`encode_labels_png`,
    decompressing only up to its row; None outside the image."""
    w, h, depth, ctype, z = _idat(data)
    if not (0 <= col < w and 0 <= row < h):
        return None
    if depth != 16 or ctype != 0:
        raise ValueError("label image is not 16-bit grayscale")
    stride = 1 + 2 * w
    need = (row + 1) * stride
    d = zlib.decompressobj()
    buf = bytearray()
    for i in range(0, len(z), 1 << 16):
        buf += d.decompress(z[i:i + (1 << 16)], max(0, need - len(buf)) or 1)
        if len(buf) >= need:
            break
        while d.unconsumed_tail and len(buf) < need:
            buf += d.decompress(d.unconsumed_tail, need - len(buf))
        if len(buf) >= need:
            break
    off = row * stride
    if buf[off] != 0:
        raise ValueError("label image uses PNG filters; store it with encode_labels_png")
    v = int.from_bytes(buf[off + 1 + 2 * col: off + 3 + 2 * col], "big")
    return v & ~OBSTACLE_BIT if _marks_obstacles(data) else v


def decode_labels_and_obstacles_png(data: bytes):
    """``(labels, obstacles)`` of PNG bytes written by :func:`encode_labels_png`: the label
    array (rows, cols) ``int32`` and the obstacles (bool, the same shape), None when the
    image carries none; one decompression (needs numpy)."""
    import numpy as np

    w, h, depth, ctype, z = _idat(data)
    if depth != 16 or ctype != 0:
        raise ValueError("label image is not 16-bit grayscale")
    raw = np.frombuffer(zlib.decompress(z), np.uint8).reshape(h, 1 + 2 * w)
    if raw[:, 0].any():
        raise ValueError("label image uses PNG filters; store it with encode_labels_png")
    a = raw[:, 1:].copy().view(">u2").reshape(h, w).astype(np.int32)
    if not _marks_obstacles(data):
        return a, None
    return a & ~OBSTACLE_BIT, (a & OBSTACLE_BIT) > 0


def decode_labels_png(data: bytes):
    """The label array (rows, cols) ``int32`` of PNG bytes written by
    :func:`encode_labels_png` (needs numpy)."""
    return decode_labels_and_obstacles_png(data)[0]


def decode_obstacles_png(data: bytes):
    """The obstacles (bool (rows, cols)) of a label image written by
    :func:`encode_labels_png` with obstacles, else None (needs numpy)."""
    return decode_labels_and_obstacles_png(data)[1]
