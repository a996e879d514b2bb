"""Memory order of grains: sort them along a Hilbert curve so that grains that touch in the
specimen sit near each other in memory (their nodes, zones and contacts follow grain order).
"""
import numpy as np


def hilbert_index(ix: np.ndarray, iy: np.ndarray, order: int) -> np.ndarray:
    """Index along the Hilbert curve of the 2^order x 2^order grid cells (ix, iy) (vectorised
    form of the classic xy -> d conversion)."""
    x, y = ix.astype(np.int64).copy(), iy.astype(np.int64).copy()
    d = np.zeros_like(x)
    s = 1 << (order - 1)
    while s > 0:
        rx = ((x & s) > 0).astype(np.int64)
        ry = ((y & s) > 0).astype(np.int64)
        d += s * s * ((3 * rx) ^ ry)
        # rotate the quadrant
        flip = ry == 0
        swap_x = flip & (rx == 1)
        x = np.where(swap_x, s - 1 - x, x)
        y = np.where(swap_x, s - 1 - y, y)
        x, y = np.where(flip, y, x), np.where(flip, x, y)
        s >>= 1
    return d


def hilbert_order(points: np.ndarray, order: int = 16) -> np.ndarray:
    """Permutation that sorts ``points`` (n, 2) along a Hilbert curve over their bounding box
    (stable, so equal cells keep their original order)."""
    p = np.asarray(points, float)
    if len(p) < 2:
        return np.arange(len(p))
    lo, hi = p.min(0), p.max(0)
    span = float(max(hi - lo)) or 1.0
    n = (1 << order) - 1
    ij = np.clip(((p - lo) / span * n).astype(np.int64), 0, n)
    return np.argsort(hilbert_index(ij[:, 0], ij[:, 1], order), kind="stable")
