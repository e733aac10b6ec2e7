"""Scan noise, applied in place to a ``uint8`` image in bands of rows so a 16000 x 16000 px
plan needs no second full-size array. ``amount`` 0 = none, 1 = a poor scan."""

from __future__ import annotations

import cv2
import numpy as np

BAND = 512  # rows per band


def scan_noise(img: np.ndarray, amount: float, rng, ink: int) -> None:
    """Blueprint scan: dark speckle dots, paper grain, then a slight blur."""
    rows, cols = img.shape
    n = int(amount * 1e-3 * rows * cols)
    if n:
        rr = rng.integers(0, rows, n)
        cc = rng.integers(0, cols, n)
        img[rr, cc] = np.minimum(img[rr, cc], ink + rng.integers(0, 80, n)).astype(np.uint8)
    for r0 in range(0, rows, BAND):
        r1 = min(rows, r0 + BAND)
        band = img[r0:r1].astype(np.int16)
        band += rng.normal(0.0, 6.0 * amount, band.shape).astype(np.int16)
        img[r0:r1] = np.clip(band, 0, 255).astype(np.uint8)
    banded_blur(img, 0.4 + 0.6 * amount)


def banded_blur(img: np.ndarray, sigma: float) -> None:
    """``cv2.GaussianBlur`` in place, band by band, with the same result as on the whole
    image: each band is blurred with ``pad`` rows of unblurred context above and below."""
    rows = img.shape[0]
    pad = int(np.ceil(4 * sigma)) + 2
    prev_tail = None
    for r0 in range(0, rows, BAND):
        r1 = min(rows, r0 + BAND)
        a0, a1 = max(0, r0 - pad), min(rows, r1 + pad)
        src = img[a0:a1].copy()
        if prev_tail is not None:  # rows above this band as they were before blurring
            src[: r0 - a0] = prev_tail[-(r0 - a0):]
        prev_tail = img[max(0, r1 - pad):r1].copy()
        ksize = 2 * int(np.ceil(4 * sigma)) + 1
        out = cv2.GaussianBlur(src, (ksize, ksize), sigma)
        img[r0:r1] = out[r0 - a0: r0 - a0 + (r1 - r0)]


def occupancy_noise(img: np.ndarray, amount: float, rng, free: int, occupied: int) -> None:
    """Occupancy scan: isolated occupied cells (sensor clutter) in free space."""
    rows, cols = img.shape
    n = int(amount * 1e-3 * rows * cols)
    if n:
        rr = rng.integers(0, rows, n)
        cc = rng.integers(0, cols, n)
        hit = img[rr, cc] == free
        img[rr[hit], cc[hit]] = occupied
