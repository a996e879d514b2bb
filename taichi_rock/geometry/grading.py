"""Contact stiffness of a graded tessellation: kn, ks follow the local density of grain boundaries.

In a bonded grain assembly each grain boundary crossed adds a compliance 1 / kn per unit length of
contact, so the joints' share of the rock's compliance is proportional to the grain-boundary length
per unit area, rho (1/m). With one kn (Pa/m) a region of grains r times smaller has r times the
joints and is softer (1 / E = 1 / E_grain + c rho / kn). Grading is a numerical device (fine grains
where the stress varies fast), not a change of rock, so kn and ks are scaled by rho / rho1, rho1
the density of a uniform tessellation of the calibrated grain edge d1: the joints' compliance per
unit area, and with it the modulus, stays that of d1 (as PFC's bonds take their stiffness from a
modulus and the particle size).

Two ways to know rho:

- ``joint-density`` (the default since session 37): measured on the tessellation, each grain's
  boundary length over its area, averaged over the grain and its neighbours.
- ``size-function`` (sessions 27-36): from the size function that was asked for, rho / rho1 =
  d1 / h(x). The density-weighted Lloyd relaxation does not deliver that grading (likely because a
  converged centroidal Voronoi tessellation's cells grow as density^(-1/4), not ^(-1/2); not
  measured): round the tunnel at ``coarse`` the cells next to the wall are larger than asked for
  and those away from it smaller, so the wall ring came out stiffer than the rock
  (docs/tunnel_elastic_coconino_size_function.md against docs/tunnel_elastic_coconino.md).

Strengths are stresses and are not scaled. NumPy only.
"""
from __future__ import annotations

import functools

import numpy as np

from .topology import Tessellation

MEASURES = ("joint-density", "size-function")


def _areas_and_boundaries(tess: Tessellation):
    """(owner, A, L, a, b): the grain of each cell (``tess.parent`` or the cell itself), each grain's
    area A and half of its boundary length L shared with other grains, and the grain pairs (a, b)
    of those shared edges."""
    areas = tess.cell_areas()
    inner, _ = tess.edges()
    owner = np.arange(len(areas)) if tess.parent is None else np.asarray(tess.parent)
    G = int(owner.max()) + 1
    A = np.bincount(owner, areas, G)
    a, b = owner[inner[:, 2]], owner[inner[:, 3]]
    keep = a != b
    a, b = a[keep], b[keep]
    length = np.linalg.norm(tess.vertices[inner[keep, 0]] - tess.vertices[inner[keep, 1]], axis=1)
    L = 0.5 * (np.bincount(a, length, G) + np.bincount(b, length, G))
    return owner, A, L, a, b


def grain_joint_density(tess: Tessellation, smooth: bool = True) -> np.ndarray:
    """Grain-boundary length per unit area (1/m) of each cell: half of every interior edge it shares
    with another grain, over its area. With ``smooth`` the ratio of the sums over the grain and the
    grains it touches (a local mean that a single odd cell does not dominate). Cells cut into
    sub-grains (``tess.parent``) are measured as their whole grains, the chords not counted."""
    owner, A, L, a, b = _areas_and_boundaries(tess)
    if smooth:
        pairs = np.unique(np.sort(np.column_stack([a, b]), 1), axis=0)
        An, Ln = A.copy(), L.copy()
        for i, j in ((0, 1), (1, 0)):
            np.add.at(An, pairs[:, i], A[pairs[:, j]])
            np.add.at(Ln, pairs[:, i], L[pairs[:, j]])
        A, L = An, Ln
    rho = L / A
    return rho if tess.parent is None else rho[owner]


@functools.cache
def uniform_joint_density() -> float:
    """rho1 d1 of this code's uniform tessellation (mean grain edge d1): the grain-boundary length
    per unit area of the grains away from the edges of a 16 d1 square, times d1 (dimensionless;
    1.234 for seed 0; regular hexagons of edge d1 give 2 / sqrt(3) = 1.155, and the irregular cells'
    shorter edges make the mean edge smaller for the same cell size)."""
    from .assembly import tessellate
    from .shapes import rectangle
    d1, n = 1e-3, 16
    tess = tessellate(rectangle(n * d1, n * d1), d1, 0)
    cen = np.array([tess.vertices[c].mean(0) for c in tess.cells])
    inner = np.minimum(cen, n * d1 - cen).min(1) > 3 * d1
    _, A, L, _, _ = _areas_and_boundaries(tess)
    return float(L[inner].sum() / A[inner].sum() * d1)


def graded_stiffness_scale(asm, size_function, d1: float, measure: str = "joint-density") -> np.ndarray:
    """Factor on the contact stiffnesses kn, ks of each sub-contact of a graded tessellation
    (``size_function`` h(x, y) -> local grain edge asked for, at most d1): 1 where h = d1, else
    rho / rho1 (at least 1), rho the joint density by ``measure`` (module docstring): the mean of the
    two grains' measured densities (``joint-density``), or d1 / h at the sub-contact's node
    (``size-function``)."""
    if measure not in MEASURES:
        raise ValueError(f"stiffness grading measure {measure!r}; valid: {', '.join(MEASURES)}")
    h = np.asarray(size_function(asm.node_ref[asm.sc_a, 0], asm.node_ref[asm.sc_a, 1]), float)
    if np.any(h <= 0) or not np.all(np.isfinite(h)):
        raise ValueError("size_function must give positive, finite grain edges")
    if measure == "size-function":
        return np.maximum(float(d1) / h, 1.0)
    rho = grain_joint_density(asm.tessellation)
    g = asm.sc_grains
    s = float(d1) * 0.5 * (rho[g[:, 0]] + rho[g[:, 1]]) / uniform_joint_density()
    return np.where(h >= float(d1) * (1 - 1e-9), 1.0, np.maximum(s, 1.0))
