"""Shared-vertex topology of a tessellation and clean-up of degenerate cells.

Cells come from shapely as independent polygons; here their vertices are snapped into one
global vertex list, and edges much shorter than the grain size are collapsed so that no
sliver edge makes a tiny zone. Specimen corners and curved-boundary vertices are pinned,
vertices on the specimen boundary stay on it, so the cells still tile the specimen exactly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import shapely.prepared
from scipy.spatial import cKDTree

PINNED, BOUNDARY, INTERIOR = 2, 1, 0


@dataclass
class Tessellation:
    """Cells as counter-clockwise vertex-index loops into ``vertices`` (m)."""
    vertices: np.ndarray          # (nv, 2)
    cells: list                   # list of int arrays
    vertex_kind: np.ndarray       # PINNED / BOUNDARY / INTERIOR
    collapsed_edges: int = 0
    parent: np.ndarray | None = None  # grain of each cell when grains are cut into sub-grains (subgrains.py)

    def edges(self):
        """(interior_edges, boundary_edges): arrays of (u, v, cell_left[, cell_right]) rows.

        For an interior edge u->v runs counter-clockwise around cell_left and v->u around
        cell_right. Raises if an edge is shared by more than two cells (a T-junction).
        """
        table = {}
        for c, loop in enumerate(self.cells):
            n = len(loop)
            for k in range(n):
                u, v = int(loop[k]), int(loop[(k + 1) % n])
                key = (min(u, v), max(u, v))
                table.setdefault(key, []).append((c, u, v))
        inner, outer = [], []
        for key, uses in table.items():
            if len(uses) == 1:
                c, u, v = uses[0]
                outer.append((u, v, c))
            elif len(uses) == 2:
                (c0, u0, v0), (c1, u1, v1) = uses
                if not (u0 == v1 and v0 == u1):
                    raise ValueError(f"edge {key} is traversed in the same direction by cells {c0} and {c1}")
                inner.append((u0, v0, c0, c1))
            else:
                raise ValueError(f"edge {key} is shared by {len(uses)} cells")
        return np.array(inner, dtype=np.int64).reshape(-1, 4), np.array(outer, dtype=np.int64).reshape(-1, 3)

    def cell_areas(self) -> np.ndarray:
        a = np.empty(len(self.cells))
        for i, loop in enumerate(self.cells):
            p = self.vertices[loop]
            a[i] = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        return a

    def edge_lengths(self):
        inner, outer = self.edges()
        li = np.linalg.norm(self.vertices[inner[:, 0]] - self.vertices[inner[:, 1]], axis=1)
        lo = np.linalg.norm(self.vertices[outer[:, 0]] - self.vertices[outer[:, 1]], axis=1)
        return li, lo


def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


def from_polygons(polys: list, specimen, collapse_m: float) -> Tessellation:
    """Build a shared-vertex tessellation from CCW shapely polygons and collapse short edges."""
    scale = specimen.length_scale
    snap = 1e-9 * scale
    coords, owner = [], []
    for c, p in enumerate(polys):
        xy = np.asarray(p.exterior.coords)[:-1]
        coords.append(xy)
        owner.append(np.full(len(xy), c))
    P = np.vstack(coords)
    parent = np.arange(len(P))
    for i, j in cKDTree(P).query_pairs(snap):
        ri, rj = _find(parent, i), _find(parent, j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    root = np.array([_find(parent, i) for i in range(len(P))])
    uniq, inv = np.unique(root, return_inverse=True)
    V = P[uniq].copy()
    loops, k = [], 0
    for xy in coords:
        loops.append(inv[k:k + len(xy)])
        k += len(xy)

    # classify vertices
    kind = np.full(len(V), INTERIOR, dtype=np.int8)
    bnd = specimen.polygon.boundary
    d = shapely.distance(shapely.points(V), bnd)
    kind[d < 1e3 * snap] = BOUNDARY
    if len(specimen.pinned):
        dd, idx = cKDTree(V).query(specimen.pinned)
        kind[idx[dd < 1e3 * snap]] = PINNED

    tess = Tessellation(V, [_dedupe(l) for l in loops], kind)
    tess.collapsed_edges = _collapse_short_edges(tess, collapse_m, specimen)
    return tess


def _dedupe(loop):
    loop = np.asarray(loop)
    keep = loop != np.roll(loop, -1)
    return loop[keep]


def _boundary_segments(specimen) -> np.ndarray:
    rings = [specimen.polygon.exterior, *specimen.polygon.interiors]
    segs = []
    for r in rings:
        xy = np.asarray(r.coords)
        segs.append(np.stack([xy[:-1], xy[1:]], axis=1))
    return np.concatenate(segs)


def _segments_near(p, segs, tol):
    a, b = segs[:, 0], segs[:, 1]
    ab = b - a
    w = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    d = np.linalg.norm(a + w[:, None] * ab - p, axis=1)
    return set(np.nonzero(d < tol)[0].tolist())


def _project(p, seg):
    a, b = seg
    ab = b - a
    w = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0, 1)
    return a + w * ab


def _area(P) -> float:
    return 0.5 * float(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1]))


def _loop_ok(P) -> bool:
    if len(P) < 3:
        return False
    area = 0.5 * np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1])
    return area > 0 and shapely.geometry.Polygon(P).is_valid


def _collapse_short_edges(t: Tessellation, tol: float, specimen=None) -> int:
    """Collapse edges shorter than ``tol``, shortest first; returns how many were collapsed.

    A collapse is made only if it keeps the tessellation an exact partition of the specimen:
    two boundary vertices merge only when they lie on the same straight boundary segment
    (the merged vertex is put on it, or on the pinned one), an interior vertex moves onto a
    boundary vertex, and every cell touched must stay a simple polygon of positive area.
    """
    from collections import defaultdict
    V, kind = t.vertices, t.vertex_kind
    cells = [list(map(int, l)) for l in t.cells]
    inc = defaultdict(set)
    for ci, l in enumerate(cells):
        for v in l:
            inc[v].add(ci)
    segs = _boundary_segments(specimen) if specimen is not None else None
    domain = None if specimen is None else shapely.prepared.prep(specimen.polygon.buffer(1e-9 * specimen.length_scale))
    stol = 1e-6 * (specimen.length_scale if specimen is not None else 1.0)
    total = 0
    for _ in range(20):
        cand = {}
        for loop in cells:
            for u, v in zip(loop, loop[1:] + loop[:1]):
                L = float(np.hypot(*(V[u] - V[v])))
                if L < tol:
                    cand[(min(u, v), max(u, v))] = L
        changed = False
        for (u, v), _L in sorted(cand.items(), key=lambda kv: kv[1]):
            if u not in inc or v not in inc or float(np.hypot(*(V[u] - V[v]))) >= tol:
                continue
            ku, kv_ = kind[u], kind[v]
            if ku == PINNED and kv_ == PINNED:
                continue
            keep, drop = (u, v) if ku >= kv_ else (v, u)
            pos = V[keep].copy()
            if kind[drop] != INTERIOR:  # both on the boundary: only along one straight segment
                if segs is None:
                    continue
                common = _segments_near(V[keep], segs, stol) & _segments_near(V[drop], segs, stol)
                if not common:
                    continue
                if kind[keep] == BOUNDARY:
                    pos = _project(0.5 * (V[u] + V[v]), segs[min(common)])
            elif kind[keep] == INTERIOR:
                pos = 0.5 * (V[u] + V[v])
            affected = inc[u] | inc[v]
            trial = V.copy()
            trial[keep] = pos
            new_loops, ok = {}, True
            area_before = sum(_area(V[cells[ci]]) for ci in affected)
            area_after = 0.0
            for ci in affected:
                l2 = [keep if x == drop else x for x in cells[ci]]
                l2 = [x for k, x in enumerate(l2) if x != l2[k - 1]] if len(l2) > 1 else l2
                if len(set(l2)) != len(l2) or not _loop_ok(trial[l2]) or (
                        domain is not None and not domain.contains(shapely.geometry.Polygon(trial[l2]))):
                    ok = False
                    break
                new_loops[ci] = l2
                area_after += _area(trial[l2])
            if not ok or abs(area_after - area_before) > 1e-12 * max(area_before, 1e-300):
                continue  # the collapse would not keep an exact partition of the specimen
            V[keep] = pos
            for ci, l2 in new_loops.items():
                cells[ci] = l2
            inc[keep] |= inc.pop(drop)
            total += 1
            changed = True
        if not changed:
            break
    used = np.unique(np.concatenate([np.asarray(l) for l in cells]))
    newid = -np.ones(len(V), dtype=np.int64)
    newid[used] = np.arange(len(used))
    t.vertices = V[used]
    t.vertex_kind = kind[used]
    t.cells = [newid[np.asarray(l)] for l in cells]
    return total
