"""Boundary conditions: rigid platens (velocity or servo control), pressure on free
boundaries that follows the current normal, gravity, fixed nodes.

A platen is a rigid straight line ``{x : x . n = level}`` whose unit normal ``n`` points
into the specimen. A node that crosses it feels a penalty normal force
``k_p L (level - x . n)`` and a frictional tangential force (incremental spring capped at
``tan(friction) * F_n``), where ``L`` is the node's tributary boundary length.
Moving the platen into the specimen increases ``level``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .params import ParameterError, _check_range

VELOCITY, SERVO = 0, 1


@dataclass
class Platen:
    """A rigid platen acting on ``nodes`` (node ids) with inward unit ``normal``.

    stiffness_pa_per_m: penalty stiffness per tributary length (default: the rock's mean kn).
    friction_deg: platen-specimen friction angle (the LdB tests used 25 deg).
    velocity: platen speed along its normal (m per unit time; m/step with mass scaling).
    """
    nodes: np.ndarray
    normal: tuple
    friction_deg: float = 0.0
    stiffness_pa_per_m: float | None = None
    velocity: float = 0.0
    name: str = "platen"

    def __post_init__(self):
        _check_range(f"{self.name}.friction_deg", self.friction_deg, 0, 90, hi_open=True, unit="deg")
        n = np.asarray(self.normal, float)
        if abs(np.linalg.norm(n) - 1) > 1e-9:
            raise ParameterError(f"{self.name}.normal must be a unit vector, got {self.normal}")
        if self.stiffness_pa_per_m is not None:
            _check_range(f"{self.name}.stiffness_pa_per_m", self.stiffness_pa_per_m, 0, None, lo_open=True,
                         unit="Pa/m")


@dataclass
class Loading:
    """Everything applied to an assembly: platens, boundary pressures, gravity, fixities.

    pressures: {boundary tag: pressure in Pa (compression positive, acting along -outward normal)}
    tractions: {boundary tag: (t_x, t_y) in Pa, a fixed-direction traction (e.g. shear on a face)}
    fixed: {node id: mask} with mask 1 = x fixed, 2 = y fixed, 3 = both (velocity held at 0)
    """
    platens: list = field(default_factory=list)
    pressures: dict = field(default_factory=dict)
    tractions: dict = field(default_factory=dict)
    gravity_m_s2: tuple = (0.0, 0.0)
    fixed: dict = field(default_factory=dict)

    def validate(self, assembly):
        for tag, p in self.pressures.items():
            _check_range(f"pressure on {tag!r}", p, None, None, unit="Pa")
            if tag not in assembly.tags:
                raise ParameterError(f"pressure on unknown boundary {tag!r}; boundaries: {assembly.tags}")
        for tag, t in self.tractions.items():
            if tag not in assembly.tags or len(t) != 2:
                raise ParameterError(f"traction on {tag!r} must be (t_x, t_y) on a known boundary {assembly.tags}")
        for k, m in self.fixed.items():
            if not (0 <= int(k) < assembly.n_nodes) or int(m) not in (1, 2, 3):
                raise ParameterError(f"fixed node {k} with mask {m}: node must be in [0, {assembly.n_nodes}) "
                                     "and mask in {1, 2, 3}")


def node_boundary_lengths(assembly) -> np.ndarray:
    """Tributary free-boundary length of each node (half of each adjacent free segment)."""
    L = np.zeros(assembly.n_nodes)
    p = assembly.node_ref[assembly.seg_nodes]
    seg_len = np.linalg.norm(p[:, 1] - p[:, 0], axis=1)
    np.add.at(L, assembly.seg_nodes[:, 0], 0.5 * seg_len)
    np.add.at(L, assembly.seg_nodes[:, 1], 0.5 * seg_len)
    return L


def segment_loads(assembly, stress, tags):
    """Per-segment boundary loads that make the free boundary ``tags`` carry the tractions of a given
    stress field: for each free-boundary segment the traction t = sigma(x_m) . n at its midpoint
    x_m (reference configuration, outward unit normal n), split into the pressure -n . t (which
    follows the current normal, as ``Loading.pressures``) and the tangential rest (fixed in
    direction, as ``Loading.tractions``). ``stress``: callable of points (n, 2) -> tensors (n, 2, 2),
    Pa, tension positive. Segments on other boundaries get 0.

    Returns (pressure (n_seg,), traction (n_seg, 2)) for ``Model.set_segment_loads``."""
    unknown = [t for t in tags if t not in assembly.tags]
    if unknown:
        raise ParameterError(f"segment loads on unknown boundaries {unknown}; boundaries: {assembly.tags}")
    p = assembly.node_ref[assembly.seg_nodes]
    e = p[:, 1] - p[:, 0]
    n = np.column_stack([e[:, 1], -e[:, 0]]) / np.linalg.norm(e, axis=1)[:, None]
    pressure, traction = np.zeros(len(e)), np.zeros((len(e), 2))
    on = np.isin(assembly.seg_tag, [assembly.tags.index(t) for t in tags])
    if on.any():
        t = np.einsum("nij,nj->ni", stress(0.5 * (p[on, 0] + p[on, 1])), n[on])
        tn = np.sum(t * n[on], axis=1)
        pressure[on] = -tn
        traction[on] = t - tn[:, None] * n[on]
    return pressure, traction


def flat_platens(assembly, friction_deg=0.0, stiffness_pa_per_m=None, bottom_tag="bottom", top_tag="top"):
    """Bottom and top platens on the nodes of the tagged boundaries (UCS, triaxial)."""
    return [Platen(assembly.nodes_tagged(bottom_tag), (0.0, 1.0), friction_deg, stiffness_pa_per_m, name="bottom"),
            Platen(assembly.nodes_tagged(top_tag), (0.0, -1.0), friction_deg, stiffness_pa_per_m, name="top")]


def disc_platens(assembly, friction_deg=0.0, stiffness_pa_per_m=None, tag="rim", arc_deg=60.0):
    """Flat platens below and above a disc; candidate nodes lie within ``arc_deg`` of the poles."""
    nodes = assembly.nodes_tagged(tag)
    xy = assembly.node_ref[nodes]
    ang = np.degrees(np.arctan2(xy[:, 0], xy[:, 1]))  # 0 at the top pole
    top = nodes[np.abs(ang) < arc_deg]
    bot = nodes[np.abs(np.abs(ang) - 180.0) < arc_deg]
    return [Platen(bot, (0.0, 1.0), friction_deg, stiffness_pa_per_m, name="bottom"),
            Platen(top, (0.0, -1.0), friction_deg, stiffness_pa_per_m, name="top")]


def tan_deg(a):
    return math.tan(math.radians(a))
