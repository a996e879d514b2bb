"""Kirsch's solution: the elastic stress round a circular hole in an infinite plate.

The plate carries far-field compression ``s0`` vertically and ``k0 s0`` horizontally (compression
positive in the arguments, as the tunnel's options); the hole of ``radius`` is free. Stresses are
returned tension positive (the package convention), at points given relative to the hole's
centre, with theta measured from the horizontal (x) axis. With the far-field stresses
Sx = -k0 s0, Sy = -s0, P = (Sx + Sy) / 2, Q = (Sx - Sy) / 2 and q = radius^2 / r^2
(e.g. Jaeger, Cook and Zimmerman, Fundamentals of Rock Mechanics, 4th ed., Sec. 8.4):

    sigma_rr = P (1 - q) + Q (1 - 4 q + 3 q^2) cos 2 theta
    sigma_tt = P (1 + q) - Q (1 + 3 q^2) cos 2 theta
    sigma_rt = -Q (1 + 2 q - 3 q^2) sin 2 theta

At the wall sigma_rr = sigma_rt = 0 and sigma_tt is -(3 - k0) s0 at the sidewalls (theta = 0, 180
deg) and -(3 k0 - 1) s0 at crown and invert (90, 270 deg).

The field is in equilibrium everywhere outside the hole, so a finite plate whose outer boundary
carries the tractions sigma . n of this field (``taichi_rock.loading.segment_loads``) has Kirsch's
field as its exact elastic answer, whatever its size: the tunnel's ``boundary = kirsch``.
"""
from __future__ import annotations

import numpy as np


def kirsch_polar(rel, radius, s0, k0):
    """(sigma_rr, sigma_tt, sigma_rt, r, theta) at points ``rel`` (n, 2) relative to the centre (Pa,
    tension positive; r in m, theta in rad from the x axis)."""
    rel = np.atleast_2d(np.asarray(rel, float))
    r = np.hypot(rel[:, 0], rel[:, 1])
    th = np.arctan2(rel[:, 1], rel[:, 0])
    P, Q = 0.5 * (-k0 * s0 - s0), 0.5 * (-k0 * s0 + s0)
    q = (radius / r) ** 2
    c2, s2 = np.cos(2 * th), np.sin(2 * th)
    s_rr = P * (1 - q) + Q * (1 - 4 * q + 3 * q * q) * c2
    s_tt = P * (1 + q) - Q * (1 + 3 * q * q) * c2
    s_rt = -Q * (1 + 2 * q - 3 * q * q) * s2
    return s_rr, s_tt, s_rt, r, th


def kirsch_stress(rel, radius, s0, k0):
    """Cartesian stress tensors (n, 2, 2) of Kirsch's field at points ``rel`` relative to the centre
    (Pa, tension positive)."""
    s_rr, s_tt, s_rt, _, th = kirsch_polar(rel, radius, s0, k0)
    er = np.column_stack([np.cos(th), np.sin(th)])
    et = np.column_stack([-np.sin(th), np.cos(th)])
    return (s_rr[:, None, None] * np.einsum("ni,nj->nij", er, er)
            + s_tt[:, None, None] * np.einsum("ni,nj->nij", et, et)
            + s_rt[:, None, None] * (np.einsum("ni,nj->nij", er, et) + np.einsum("ni,nj->nij", et, er)))
