"""The Assembly: grains, their zones and nodes, and the sub-contacts that join them (NumPy only).

Each grain owns its nodes. A grain edge shared by grains A and B carries one sub-contact
per node along it (ends and subdivision points), joining A's node to B's coincident node,
with a tributary length (half a segment at the ends, a whole one inside). Free boundary
segments keep the name of the specimen feature they lie on (``top``, ``rim``, ``notch`` ...).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..params import ParameterError, Rock
from .minerals import assign_minerals
from .ordering import hilbert_order
from .subgrains import split_cells
from .tessellation import cell_pieces, lloyd_cells, seed_count
from .topology import Tessellation, from_polygons
from .zoning import boundary_points, triangulate_grain


@dataclass
class Assembly:
    """Plain arrays describing a grain-based model. Lengths in m, areas in m^2 (per m thickness).

    nodes:       node_ref (n_nodes, 2) reference positions; node_grain (n_nodes,)
    zones:       zone_nodes (n_zones, 3) CCW node ids; zone_grain (n_zones,)
    grains:      grain_mineral (n_grains,); grain_ring_ptr/grain_ring_nodes: CSR of each grain's
                 boundary nodes in CCW order (for output)
    sub-contacts: sc_a, sc_b (nodes of grains A, B), sc_prev, sc_next (A's neighbours along the
                 edge, for the current tangent), sc_length (tributary, m), sc_type (contact type),
                 sc_edge (grain edge id), sc_grains (n_sc, 2)
    contact types: type_minerals (n_types, 2); type_params: list of ContactParams; type_intra
                 (n_types,) True for intra-granular contacts (between sub-grains of one grain)
    breakable grains: grain_parent (n_grains,) the unbroken grain each (sub-)grain belongs to
                 (the identity when grains are whole)
    graded stiffness: sc_stiffness_scale (n_sc,) factor on the contact type's kn and ks of each
                 sub-contact (None: 1 everywhere; see ``grading.graded_stiffness_scale``)
    free boundary: seg_nodes (n_seg, 2), CCW around the owning grain (outward normal (t_y, -t_x));
                 seg_tag (n_seg,) into ``tags``
    """
    specimen: object
    rock: Rock
    tessellation: Tessellation
    node_ref: np.ndarray
    node_grain: np.ndarray
    zone_nodes: np.ndarray
    zone_grain: np.ndarray
    grain_mineral: np.ndarray
    grain_ring_ptr: np.ndarray
    grain_ring_nodes: np.ndarray
    sc_a: np.ndarray
    sc_b: np.ndarray
    sc_prev: np.ndarray
    sc_next: np.ndarray
    sc_length: np.ndarray
    sc_type: np.ndarray
    sc_edge: np.ndarray
    sc_grains: np.ndarray
    type_minerals: np.ndarray
    type_params: list
    seg_nodes: np.ndarray
    seg_tag: np.ndarray
    tags: list
    seed: int = 0
    info: dict = field(default_factory=dict)
    grain_parent: np.ndarray | None = None  # None: whole grains
    type_intra: np.ndarray | None = None  # None: no intra-granular contact types
    sc_stiffness_scale: np.ndarray | None = None  # None: the contact types' stiffnesses as they are

    def intra_subcontacts(self) -> np.ndarray:
        """Boolean mask of the sub-contacts that are intra-granular (inside a breakable grain)."""
        if self.type_intra is None or not len(self.type_intra):
            return np.zeros(self.n_subcontacts, dtype=bool)
        return self.type_intra[self.sc_type]

    @property
    def n_nodes(self):
        return len(self.node_ref)

    @property
    def n_zones(self):
        return len(self.zone_nodes)

    @property
    def n_grains(self):
        return len(self.grain_mineral)

    @property
    def n_subcontacts(self):
        return len(self.sc_a)

    def zone_areas(self) -> np.ndarray:
        p = self.node_ref[self.zone_nodes]
        return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                      - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))

    def nodes_tagged(self, tag: str) -> np.ndarray:
        """Unique node ids on free-boundary segments with this tag."""
        if tag not in self.tags:
            return np.zeros(0, dtype=np.int64)
        return np.unique(self.seg_nodes[self.seg_tag == self.tags.index(tag)])

    def summary(self) -> dict:
        t = self.tessellation
        inner, _ = t.edges()
        li = np.linalg.norm(t.vertices[inner[:, 0]] - t.vertices[inner[:, 1]], axis=1)
        out = {"n_grains": self.n_grains, "n_zones": self.n_zones, "n_nodes": self.n_nodes,
               "n_contacts": int(self.sc_edge.max() + 1) if len(self.sc_edge) else 0,
               "n_subcontacts": self.n_subcontacts}
        if t.parent is not None:  # breakable grains: the grain edges are those between different grains
            li = li[t.parent[inner[:, 2]] != t.parent[inner[:, 3]]]
            out.update(n_grains=int(t.parent.max()) + 1 if len(t.parent) else 0, n_subgrains=self.n_grains,
                       n_intra_subcontacts=int(self.intra_subcontacts().sum()))
        out.update(grain_edge_mean_m=float(li.mean()) if len(li) else 0.0,
                   grain_edge_min_m=float(li.min()) if len(li) else 0.0,
                   collapsed_edges=int(t.collapsed_edges))
        return out


def tessellate(specimen, d1: float, seed: int, lloyd_iterations: int = 20, collapse_fraction: float = 0.2,
               size_function=None, correct_edge_length: bool = True) -> Tessellation:
    """Seeded Lloyd-relaxed Voronoi tessellation of ``specimen`` with mean grain edge ``d1``."""
    if d1 <= 0:
        raise ParameterError(f"grain_edge_m = {d1!r} must be > 0")
    if d1 > 0.5 * _min_extent(specimen):
        raise ParameterError(f"grain_edge_m = {d1:g} m is too large for the specimen (valid: <= half its smallest "
                             f"extent, {0.5 * _min_extent(specimen):g} m)")
    n = seed_count(specimen.polygon, d1, size_function, np.random.default_rng(seed))
    for attempt in range(2):
        rng = np.random.default_rng(seed)
        cells = cell_pieces(lloyd_cells(specimen.polygon, n, rng, lloyd_iterations, size_function))
        # grains in Hilbert-curve order: neighbours in the specimen are neighbours in memory
        cells = [cells[i] for i in hilbert_order(np.array([[c.centroid.x, c.centroid.y] for c in cells]))]
        tess = from_polygons(cells, specimen, collapse_fraction * (d1 if size_function is None else
                                                                   _min_size(specimen, size_function)))
        if not correct_edge_length or size_function is not None:
            break
        li, _ = tess.edge_lengths()
        ratio = float(li.mean()) / d1 if len(li) else 1.0
        if abs(ratio - 1.0) < 0.04 or n < 8:
            break
        n = max(2, int(round(n * ratio ** 2)))
    return tess


def _min_extent(spec):
    x0, y0, x1, y1 = spec.polygon.bounds
    return min(x1 - x0, y1 - y0)


def _min_size(spec, size_function):
    x0, y0, x1, y1 = spec.polygon.bounds
    g = np.meshgrid(np.linspace(x0, x1, 50), np.linspace(y0, y1, 50))
    return float(np.min(size_function(g[0].ravel(), g[1].ravel())))


def build(specimen, rock: Rock, seed: int = 0, d1: float | None = None, d2="rock", lloyd_iterations: int = 20,
          size_function=None, mineral_map=None) -> Assembly:
    """Tessellate, assign minerals, zone the grains and create the sub-contacts.

    ``d1`` defaults to the rock's ``grain_edge_m``; ``d2`` to its ``zone_edge_m`` (None: fan).
    ``mineral_map`` optionally gives the mineral index per grain from a callable of the
    grain centroids (e.g. an image threshold); otherwise minerals are drawn by volume fraction.
    """
    d1 = rock.grain_edge_m if d1 is None else float(d1)
    if isinstance(d2, str):
        d2 = rock.zone_edge_m
    if d2 is not None and d2 > d1:
        raise ParameterError(f"zone_edge_m = {d2:g} m must be <= grain_edge_m = {d1:g} m")
    tess = tessellate(specimen, d1, seed, lloyd_iterations, size_function=size_function)
    return assemble(specimen, rock, tess, seed, d2, mineral_map)


def _grain_centroids(V, cells, parent) -> np.ndarray:
    """Vertex mean of each (whole) grain; a cut grain's vertices are those of its sub-grains
    (chords add none), so the value is the whole grain's either way."""
    if parent is None:
        return np.array([V[l].mean(0) for l in cells])
    order = np.argsort(parent, kind="stable")
    starts = np.searchsorted(parent[order], np.arange(int(parent.max()) + 1))
    groups = np.split(order, starts[1:])
    return np.array([V[np.unique(np.concatenate([cells[i] for i in g]))].mean(0) for g in groups])


def assemble(specimen, rock, tess: Tessellation, seed: int, d2, mineral_map=None) -> Assembly:
    """Zones, nodes and sub-contacts of a tessellation. A rock with breakable grains
    (``rock.intra_granular``) has each grain cut along chords first (``subgrains.split_cells``);
    the grain boundaries and the mineral map stay those of the whole grains."""
    if rock.intra_granular is not None and tess.parent is None:
        tess = split_cells(tess, rock.intra_granular.cuts, np.random.default_rng([seed, 2]))
    V = tess.vertices
    cells = tess.cells
    areas = tess.cell_areas()
    if np.any(areas <= 0):
        raise ValueError(f"{int(np.sum(areas <= 0))} cells have non-positive area after clean-up")
    parent = tess.parent
    # sub-grains take their grain's mineral: the same mineral map as the unbroken rock
    parent_areas = areas if parent is None else np.bincount(parent, weights=areas)
    rng = np.random.default_rng([seed, 1])
    if mineral_map is not None:
        grain_mineral = np.asarray(mineral_map(_grain_centroids(V, cells, parent)), dtype=np.int64)
    else:
        grain_mineral = assign_minerals(parent_areas, [m.volume_fraction for m in rock.minerals], rng)
    if parent is not None:
        grain_mineral = grain_mineral[parent]

    node_ref, node_grain, zone_nodes, zone_grain = [], [], [], []
    ring_ptr, ring_nodes = [0], []
    edge_nodes = {}  # (cell, u, v) -> global node ids along u->v (inclusive of both ends)
    base = 0
    for g, loop in enumerate(cells):
        B, offs = boundary_points(V, loop, d2)
        P, T, bidx = triangulate_grain(B, d2)
        node_ref.append(P)
        node_grain.append(np.full(len(P), g))
        zone_nodes.append(T + base)
        zone_grain.append(np.full(len(T), g))
        gb = bidx + base
        ring_nodes.append(gb)
        ring_ptr.append(ring_ptr[-1] + len(gb))
        nb = len(B)
        n = len(loop)
        for i in range(n):
            u, v = int(loop[i]), int(loop[(i + 1) % n])
            s, e = offs[i], (offs[(i + 1) % n] if i + 1 < n else nb)
            idx = list(range(s, e)) + [e % nb]
            edge_nodes[(g, u, v)] = gb[idx]
        base += len(P)
    node_ref = np.vstack(node_ref)
    node_grain = np.concatenate(node_grain)
    zone_nodes = np.vstack(zone_nodes).astype(np.int64)
    zone_grain = np.concatenate(zone_grain)

    inner, outer = tess.edges()
    # contact types: one per unordered mineral pair present
    pair_id, type_minerals, type_params, type_intra = {}, [], [], []
    sc = {k: [] for k in ("a", "b", "prev", "next", "len", "type", "edge", "ga", "gb")}
    for e, (u, v, cl, cr) in enumerate(inner):
        na = edge_nodes[(cl, u, v)]
        nb_ = edge_nodes[(cr, v, u)][::-1]
        m = len(na) - 1
        L = float(np.hypot(*(V[v] - V[u])))
        seg = L / m
        mi, mj = sorted((int(grain_mineral[cl]), int(grain_mineral[cr])))
        intra = parent is not None and parent[cl] == parent[cr]
        key = (mi, mj, bool(intra))
        if key not in pair_id:
            pair_id[key] = len(type_minerals)
            type_minerals.append((mi, mj))
            type_intra.append(bool(intra))
            type_params.append(rock.intra_contact_for(mi) if intra else rock.contact_for(mi, mj))
        t = pair_id[key]
        for j in range(m + 1):
            sc["a"].append(na[j]); sc["b"].append(nb_[j])
            sc["prev"].append(na[max(j - 1, 0)]); sc["next"].append(na[min(j + 1, m)])
            sc["len"].append(0.5 * seg if j in (0, m) else seg)
            sc["type"].append(t); sc["edge"].append(e); sc["ga"].append(cl); sc["gb"].append(cr)
    segs, seg_tag, tags = [], [], []
    tol = 1e-6 * specimen.length_scale
    for u, v, c in outer:
        tag = specimen.tag_of(V[u], V[v], tol)
        if tag not in tags:
            tags.append(tag)
        ns = edge_nodes[(c, u, v)]
        for j in range(len(ns) - 1):
            segs.append((ns[j], ns[j + 1]))
            seg_tag.append(tags.index(tag))
    I = lambda k: np.asarray(sc[k], dtype=np.int64)  # noqa: E731
    return Assembly(
        specimen=specimen, rock=rock, tessellation=tess, node_ref=node_ref, node_grain=node_grain,
        zone_nodes=zone_nodes, zone_grain=zone_grain, grain_mineral=grain_mineral,
        grain_ring_ptr=np.asarray(ring_ptr, dtype=np.int64), grain_ring_nodes=np.concatenate(ring_nodes),
        sc_a=I("a"), sc_b=I("b"), sc_prev=I("prev"), sc_next=I("next"),
        sc_length=np.asarray(sc["len"], float), sc_type=I("type"), sc_edge=I("edge"),
        sc_grains=np.column_stack([I("ga"), I("gb")]).reshape(-1, 2),
        type_minerals=np.asarray(type_minerals, dtype=np.int64).reshape(-1, 2), type_params=type_params,
        seg_nodes=np.asarray(segs, dtype=np.int64).reshape(-1, 2), seg_tag=np.asarray(seg_tag, dtype=np.int64),
        tags=tags, seed=seed, info={"zone_edge_m": d2},
        grain_parent=np.arange(len(cells), dtype=np.int64) if parent is None else parent.copy(),
        type_intra=np.asarray(type_intra, dtype=bool))
