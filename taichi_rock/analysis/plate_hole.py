"""Elastic stress round a circular hole in a *finite* square plate, by finite elements.

Kirsch's solution is for an infinite plate. The tunnel of the thesis (Sec. 5.3.1) is a square
plate of width W0 = 4 D0, whose free boundary concentrates more stress at the wall than Kirsch
says, and at k0 = 0.25 the crown value is the small difference of two such concentrations. This
module gives the continuum answer for the plate as the thesis draws it, so that the DEM's elastic
stage can be checked against the right reference and the finite plate's share told apart from
the model's own error.

Problem: a square plate ``width`` x ``width`` with a central hole of ``diameter``; normal
pressures ``s0`` on top and bottom and ``k0 s0`` on left and right (compression positive in the
arguments, as the tunnel's options), the hole free. The tractions are self-equilibrated and the
hole carries no resultant, so by Michell's theorem the in-plane stress does not depend on the
elastic constants (nor on plane stress vs plane strain): the field is computed once with E = 1,
nu = 0.25. Rigid-body modes are removed by holding the bottom-centre node in x and y and the
top-centre node in x (the tunnel's own supports), which carry no load.

Method: scikit-fem, quadratic triangles (P2) on a structured mesh that maps the annulus between
the hole and the square onto rays (graded towards the wall), the stress projected onto
discontinuous linear fields and probed at the requested points. Stresses are returned tension
positive (the package convention). Accuracy (tests/test_plate_hole.py): in a plate of W / D = 40
the wall values are Kirsch's within 1 %, the forces across the plate's mid-sections balance the
applied pressures within 0.1 %, and the default mesh (128 rays x 32 cells, 1.5 s) gives the
W / D = 4 wall values within 0.1 % of a mesh twice as fine.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.sparse.linalg import spsolve

from taichi_rock.params import ParameterError


def _square_point(theta, half):
    """Point of the square boundary |x|, |y| = half on the ray at angle theta."""
    c, s = np.cos(theta), np.sin(theta)
    return half * np.column_stack([c, s]) / np.maximum(np.abs(c), np.abs(s))[:, None]


def plate_mesh(width, diameter, n_theta=128, n_r=32, grading=2.0):
    """Triangles filling the square minus the hole: n_theta rays (a multiple of 8, so the
    square's corners are nodes) with n_r cells each, cell size growing as t**grading."""
    import skfem
    a, half = 0.5 * diameter, 0.5 * width
    th = 2 * np.pi * np.arange(n_theta) / n_theta
    inner = a * np.column_stack([np.cos(th), np.sin(th)])
    outer = _square_point(th, half)
    t = (np.arange(n_r + 1) / n_r) ** grading
    p = (inner[None, :, :] + t[:, None, None] * (outer - inner)[None, :, :]).reshape(-1, 2)
    idx = np.arange((n_r + 1) * n_theta).reshape(n_r + 1, n_theta)
    i0, i1 = idx[:-1], idx[1:]
    j0, j1 = i0, np.roll(i0, -1, axis=1)
    k0, k1 = i1, np.roll(i1, -1, axis=1)
    tri = np.concatenate([np.stack([j0, j1, k1], -1).reshape(-1, 3), np.stack([j0, k1, k0], -1).reshape(-1, 3)])
    return skfem.MeshTri(p.T.copy(), tri.T.copy())


@dataclass(frozen=True)
class FinitePlateHole:
    """Elastic stress field of the loaded finite plate (see the module docstring)."""

    width: float
    diameter: float
    s0: float
    k0: float
    n_theta: int = 128
    n_r: int = 32

    def __post_init__(self):
        if not (self.width > 0 and self.diameter > 0):
            raise ParameterError(f"width {self.width} and diameter {self.diameter}: both must be > 0 (m)")
        if self.diameter >= self.width:
            raise ParameterError(f"diameter {self.diameter} m: must be < width {self.width} m")
        if self.n_theta % 8 or self.n_theta < 16 or self.n_r < 4:
            raise ParameterError(f"n_theta {self.n_theta} (a multiple of 8, >= 16), n_r {self.n_r} (>= 4)")
        object.__setattr__(self, "_field", self._solve())

    def _solve(self):
        import skfem
        from skfem.helpers import ddot, sym_grad, trace
        from skfem.models.elasticity import lame_parameters

        mesh = plate_mesh(self.width, self.diameter, self.n_theta, self.n_r)
        half = 0.5 * self.width
        e = skfem.ElementVector(skfem.ElementTriP2())
        ib = skfem.Basis(mesh, e, intorder=4)
        lam, mu = lame_parameters(1.0, 0.25)

        @skfem.BilinearForm
        def stiffness(u, v, w):
            eu = sym_grad(u)
            return 2.0 * mu * ddot(eu, sym_grad(v)) + lam * trace(eu) * trace(sym_grad(v))

        K = stiffness.assemble(ib)
        f = np.zeros(K.shape[0])
        on = {"top": lambda x: np.isclose(x[1], half), "bottom": lambda x: np.isclose(x[1], -half),
              "left": lambda x: np.isclose(x[0], -half), "right": lambda x: np.isclose(x[0], half)}
        pressure = {"top": self.s0, "bottom": self.s0, "left": self.k0 * self.s0, "right": self.k0 * self.s0}
        for side, test in on.items():
            fb = skfem.FacetBasis(mesh, e, facets=mesh.facets_satisfying(test), intorder=4)

            @skfem.LinearForm
            def traction(v, w, p=pressure[side]):
                return -p * (w.n[0] * v[0] + w.n[1] * v[1])  # pressure pushes along -n

            f += traction.assemble(fb)
        xy = mesh.p.T
        bot = np.flatnonzero(np.isclose(xy[:, 1], -half))
        top = np.flatnonzero(np.isclose(xy[:, 1], half))
        b, tp = bot[np.argmin(np.abs(xy[bot, 0]))], top[np.argmin(np.abs(xy[top, 0]))]
        nd = ib.nodal_dofs  # (2, n_vertices): x and y dofs of each vertex
        fixed = np.array([nd[0, b], nd[1, b], nd[0, tp]])
        u = np.zeros(K.shape[0])
        free = np.setdiff1d(np.arange(K.shape[0]), fixed)
        u[free] = spsolve(K[free][:, free].tocsc(), f[free])

        grad = ib.interpolate(u).grad  # (2, 2, n_elements, n_quadrature)
        eps = 0.5 * (grad + np.swapaxes(grad, 0, 1))
        tr = eps[0, 0] + eps[1, 1]
        sig = {"xx": 2 * mu * eps[0, 0] + lam * tr, "yy": 2 * mu * eps[1, 1] + lam * tr, "xy": 2 * mu * eps[0, 1]}
        db = ib.with_element(skfem.ElementDG(skfem.ElementTriP1()))
        return db, {k: db.project(v) for k, v in sig.items()}

    def stress(self, points):
        """Stress tensors (n, 2, 2), tension positive, at points (n, 2) relative to the hole's centre
        (points closer to the centre than the wall are moved out onto it)."""
        db, comp = self._field
        pts = np.array(points, dtype=float).reshape(-1, 2)
        r = np.hypot(pts[:, 0], pts[:, 1])
        r_min = 0.5 * self.diameter * (1 + 1e-6)
        inside = r < r_min
        pts[inside] *= (r_min / np.maximum(r[inside], 1e-300))[:, None]
        P = db.probes(pts.T)
        xx, yy, xy = (P @ comp[k] for k in ("xx", "yy", "xy"))
        return np.stack([np.stack([xx, xy], -1), np.stack([xy, yy], -1)], -2)

    def tangential(self, points):
        """Tangential (hoop) stress about the hole's centre at points (n, 2), tension positive."""
        pts = np.asarray(points, dtype=float)
        th = np.arctan2(pts[:, 1], pts[:, 0])
        et = np.column_stack([-np.sin(th), np.cos(th)])
        return np.einsum("ni,nij,nj->n", et, self.stress(pts), et)

    def wall(self, where):
        """Tangential wall stress, tension positive: mean of both sidewalls (0/180 deg) or of
        crown and invert (90/270 deg)."""
        ang = np.radians([0.0, 180.0] if where == "sidewall" else [90.0, 270.0])
        r = 0.5 * self.diameter * (1 + 1e-9)
        return float(self.tangential(r * np.column_stack([np.cos(ang), np.sin(ang)])).mean())


@functools.lru_cache(maxsize=16)
def unit_plate(width_over_diameter: float, k0: float) -> FinitePlateHole:
    """The field for diameter 1 and s0 = 1 (scale lengths by D and stresses by s0): it depends
    on the geometry only through W / D and on the loads only through k0. Cached per process."""
    return FinitePlateHole(float(width_over_diameter), 1.0, 1.0, float(k0))
