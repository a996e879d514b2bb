"""Breakable grains: cut each grain into sub-grains along chords between its own vertices.

A chord joins two non-adjacent vertices of the grain, so no vertex is added to any grain
edge: the grain boundaries, their sub-contacts and the neighbours' loops stay exactly those
of the unbroken tessellation, and the only new edges are the chords (the intra-granular
contacts). Each cut takes a chord, drawn at random among those that split the piece into
parts of 30-70 % of its area (the most even one when none does), through the largest
piece of the grain so far. A triangle cannot be cut and stays whole.
"""
from __future__ import annotations

import numpy as np
import shapely.geometry

from .topology import Tessellation

BALANCE = 0.3  # a chord is a candidate if the smaller part has at least this fraction of the area


def _area(P) -> float:
    return 0.5 * float(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1]))


def _chords(V, loop):
    """(i, j, smaller-part fraction) of every chord that lies inside the loop's polygon."""
    n = len(loop)
    total = _area(V[loop])
    inside = shapely.geometry.Polygon(V[loop]).buffer(1e-9 * np.sqrt(total))
    out = []
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # adjacent (the closing edge)
            a = _area(V[loop[i:j + 1]])
            b = total - a
            if a <= 0 or b <= 0:
                continue
            seg = shapely.geometry.LineString([V[loop[i]], V[loop[j]]])
            if not inside.contains(seg):
                continue  # a chord of a non-convex piece that leaves it
            out.append((i, j, min(a, b) / total))
    return out


def _cut(V, loop, rng):
    """The two loops (CCW) of one cut, or None if the loop cannot be cut."""
    ch = _chords(V, loop)
    if not ch:
        return None
    good = [c for c in ch if c[2] >= BALANCE]
    i, j, _ = good[rng.integers(len(good))] if good else max(ch, key=lambda c: c[2])
    return np.asarray(loop[i:j + 1]), np.concatenate([loop[j:], loop[:i + 1]])


def split_cells(tess: Tessellation, cuts: int, rng: np.random.Generator) -> Tessellation:
    """A tessellation of sub-grains (same vertices) with ``parent`` = the grain each came from."""
    cells, parent = [], []
    for g, loop in enumerate(tess.cells):
        pieces = [np.asarray(loop)]
        for _ in range(int(cuts)):
            k = int(np.argmax([_area(tess.vertices[p]) for p in pieces]))
            two = _cut(tess.vertices, pieces[k], rng)
            if two is None:
                break
            pieces[k:k + 1] = list(two)
        cells.extend(pieces)
        parent.extend([g] * len(pieces))
    out = Tessellation(tess.vertices, cells, tess.vertex_kind, tess.collapsed_edges)
    out.parent = np.asarray(parent, dtype=np.int64)
    return out
