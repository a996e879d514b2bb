"""Failure-mode quantification from the failed sub-contacts of a grain-based model
(thesis Sections 3.2.3, 3.3.2, 3.4.1.4, 3.4.2.4: axial splitting and shear bands in UCS,
the diametral crack of the Brazilian test, the tip cracks and the crack-notch intersection
of the CSTBD fracture-pattern series).

Every function takes the geometry of the sub-contacts and one failure state per
sub-contact (0 intact, 1 failed in tension, 2 failed in shear: the codes of
``taichi_rock.laws.contact``) and is pure NumPy/SciPy. The geometry is either an
:class:`~taichi_rock.geometry.Assembly` or a :class:`ContactGeometry`; from an assembly a
sub-contact sits at its node of grain A (reference position unless ``positions`` are
given), its contact line is the grain edge through it (direction ``next - prev`` along
the edge) and its weight is its tributary length ``sc_length``. All statistics are
*length-weighted*: a failed sub-contact counts with its tributary length, so a crack's
weight is its length, independent of how finely the grain edges are subdivided.

Angles are in degrees. The loading axis is the direction ``axis_angle_deg`` from the x
axis (90: vertical platens, the default of every platen test). A contact *line* angle is
measured counter-clockwise from the loading axis and folded into (-90, 90]; its magnitude
in [0, 90] is what the histograms use (0: the crack is parallel to the load, as in axial
splitting). A *ray* angle (a direction from a notch tip) lies in (-180, 180].

Definitions (each is documented in full at its function):

* ``orientation_histogram``: length-weighted histogram of |line angle| of the failed
  contacts; ``fraction_within`` = failed length with |angle| <= 30 deg over all failed
  length; the dominant direction is the principal axis of the orientation tensor
  (doubled-angle mean) and ``anisotropy`` its strength (0 isotropic, 1 all parallel). The
  same numbers for *all* contacts are the reference a random choice of failures would give
  (a Voronoi tessellation has about 1/3 of its edge length within 30 deg of any axis).
* ``load_path_by_orientation``: per band of |line angle|, the intact length fraction and the
  mean normal stress of intact and failed contacts; a specimen split into columns (failed
  along the load, intact and heavily loaded across it) shows as ``locked_columns`` >> 1.
* ``crack_distance_from_diameter``: length-weighted mean |distance| of the failed contacts
  from the loading diameter over the radius (0: every failure on the diameter; a uniform
  spread over the disc gives 4/(3 pi) = 0.42).
* ``notch_tip_crack_angle``: at each notch tip, the principal direction of the failed
  contacts within a radius of the tip, directed away from it, as a kink angle from the
  notch's own continuation; compare with ``mts_kink_angle_deg`` (maximum tangential
  stress criterion, Erdogan and Sih 1963).
* ``crack_notch_intersection``: where the cracks that run away from the notch (connected
  clusters of failed contacts that leave a band around the notch) meet that band, as
  |position along the notch| / a (about 1 at the tips, 0 at the centre).
* ``shear_band``: a Hough-like search of straight bands of fixed width over all angles and
  offsets; for each angle the band holding the largest failed length; reported for the
  near-axial (|angle| < 15 deg) and the inclined (15..75 deg) angle ranges.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "INTACT", "TENSION", "SHEAR",
    "ContactGeometry",
    "contact_geometry",
    "line_angles",
    "failed_contact_orientations",
    "orientation_histogram",
    "crack_distance_from_diameter",
    "notch_tip_crack_angle",
    "crack_notch_intersection",
    "mts_kink_angle_deg",
    "shear_band",
    "failed_clusters",
]

# the state codes of taichi_rock.laws.contact (not imported: that module needs Taichi)
INTACT, TENSION, SHEAR = 0, 1, 2
MODES = {"failed": (TENSION, SHEAR), "tension": (TENSION,), "shear": (SHEAR,)}


@dataclass(frozen=True)
class ContactGeometry:
    """Where the sub-contacts are and which way their contact lines run.

    position : (C, 2) [m]; tangent : (C, 2) unit vectors along the contact line;
    length : (C,) tributary length [m] (the weight of each sub-contact);
    edge_length_m : mean length of the grain edges (contacts) the sub-contacts lie on [m],
    the grain scale used by the defaults of ``crack_notch_intersection``; None: the mean
    distance between neighbouring distinct sub-contact positions.
    """
    position: np.ndarray
    tangent: np.ndarray
    length: np.ndarray
    edge_length_m: float | None = None  # mean grain edge (a length scale for defaults)

    def __post_init__(self):
        p = np.asarray(self.position, float).reshape(-1, 2)
        t = np.asarray(self.tangent, float).reshape(-1, 2)
        L = np.asarray(self.length, float).ravel()
        if not (len(p) == len(t) == len(L)):
            raise ValueError(f"position ({len(p)}), tangent ({len(t)}) and length ({len(L)}) differ in length")
        n = np.hypot(t[:, 0], t[:, 1])
        if np.any(n <= 0):
            raise ValueError("a contact tangent has zero length")
        if np.any(L < 0):
            raise ValueError("contact lengths must be non-negative")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "tangent", t / n[:, None])
        object.__setattr__(self, "length", L)
        if self.edge_length_m is None and len(p) > 1:
            from scipy.spatial import cKDTree
            u = np.unique(p, axis=0)
            if len(u) > 1:
                dd, _ = cKDTree(u).query(u, k=2)
                object.__setattr__(self, "edge_length_m", float(np.mean(dd[:, 1])))

    def __len__(self):
        return len(self.length)

    @classmethod
    def from_assembly(cls, asm, positions=None) -> "ContactGeometry":
        """Sub-contacts of an Assembly: at A's node, along the grain edge, with ``sc_length``."""
        x = asm.node_ref if positions is None else np.asarray(positions, float)
        t = x[asm.sc_next] - x[asm.sc_prev]
        n_edges = len(np.unique(asm.sc_edge)) if len(asm.sc_edge) else 0
        edge = float(np.sum(asm.sc_length) / n_edges) if n_edges else None
        return cls(x[asm.sc_a], t, asm.sc_length, edge)

    @classmethod
    def from_segments(cls, p0, p1, n_sub: int = 1) -> "ContactGeometry":
        """Straight segments p0[i] -> p1[i], each cut into ``n_sub`` equal sub-contacts at
        the centres of the pieces (a hand-made geometry for tests)."""
        p0, p1 = np.asarray(p0, float).reshape(-1, 2), np.asarray(p1, float).reshape(-1, 2)
        n_sub = int(n_sub)
        if n_sub < 1:
            raise ValueError("n_sub must be >= 1")
        f = (np.arange(n_sub) + 0.5) / n_sub
        pos = (p0[:, None, :] + f[None, :, None] * (p1 - p0)[:, None, :]).reshape(-1, 2)
        tan = np.repeat(p1 - p0, n_sub, axis=0)
        seg = np.hypot(*(p1 - p0).T)
        L = np.repeat(seg / n_sub, n_sub)
        return cls(pos, tan, L, float(seg.mean()) if len(seg) else None)


def contact_geometry(geom, positions=None) -> ContactGeometry:
    """``geom`` as a ContactGeometry (an Assembly is converted, a ContactGeometry passed on)."""
    if isinstance(geom, ContactGeometry):
        return geom
    if hasattr(geom, "sc_a"):
        return ContactGeometry.from_assembly(geom, positions)
    raise TypeError(f"expected an Assembly or a ContactGeometry, got {type(geom).__name__}")


def _state(state, n):
    s = np.asarray(state).ravel()
    if len(s) != n:
        raise ValueError(f"state has {len(s)} entries for {n} sub-contacts")
    return s.astype(np.int64)


def _mask(s, mode):
    if mode not in MODES:
        raise ValueError(f"mode must be one of {sorted(MODES)}, got {mode!r}")
    return np.isin(s, MODES[mode])


def _wrap(a, half):
    """Wrap angles (deg) into (-half, half]."""
    a = np.asarray(a, float)
    return half - np.mod(half - a, 2.0 * half)


def _unit(angle_deg):
    r = math.radians(float(angle_deg))
    return np.array([math.cos(r), math.sin(r)])


def line_angles(tangent, axis_angle_deg=90.0):
    """Angle (deg) of contact lines from the loading axis, counter-clockwise, in (-90, 90]."""
    t = np.asarray(tangent, float).reshape(-1, 2)
    return _wrap(np.degrees(np.arctan2(t[:, 1], t[:, 0])) - axis_angle_deg, 90.0)


def _principal(angle_deg, w):
    """Doubled-angle mean: (principal line angle in (-90, 90], strength |mean e^{2i phi}|)."""
    w = np.asarray(w, float)
    tot = w.sum()
    if not tot > 0:
        return float("nan"), float("nan")
    r = np.radians(2.0 * np.asarray(angle_deg, float))
    c, s = float(np.sum(w * np.cos(r)) / tot), float(np.sum(w * np.sin(r)) / tot)
    return float(_wrap(0.5 * math.degrees(math.atan2(s, c)), 90.0)), math.hypot(c, s)


# ---------------------------------------------------------------- orientations
def failed_contact_orientations(geom, state, axis_angle_deg=90.0, positions=None) -> dict:
    """Line angles and lengths of the failed sub-contacts, split by failure mode.

    Returns ``{"tension": {...}, "shear": {...}, "failed": {...}}``, each with
    ``angle_deg`` (line angle from the loading axis, counter-clockwise, (-90, 90]),
    ``length_m`` and ``index`` (sub-contact ids) of the sub-contacts in that mode.
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    ang = line_angles(g.tangent, axis_angle_deg)
    out = {}
    for mode in ("tension", "shear", "failed"):
        m = _mask(s, mode)
        out[mode] = {"angle_deg": ang[m], "length_m": g.length[m], "index": np.nonzero(m)[0]}
    return out


def orientation_histogram(geom, state, axis_angle_deg=90.0, bin_width_deg=10.0, within_deg=30.0,
                          positions=None) -> dict:
    """Length-weighted histogram of |line angle from the loading axis| of failed contacts.

    For each group (``failed``, ``tension``, ``shear`` and ``all`` contacts, the last being
    the reference of the tessellation itself):

    * ``histogram``: length fraction per bin of |angle| over [0, 90] deg (sums to 1);
    * ``fraction_within``: length fraction with |angle| <= ``within_deg`` (axial
      splitting: cracks parallel to the load give values near 1; the tessellation alone
      gives about within_deg / 90);
    * ``dominant_angle_deg``: principal line direction of the length-weighted orientation
      tensor, signed, counter-clockwise from the loading axis, (-90, 90];
    * ``anisotropy``: |length-weighted mean of exp(2 i angle)|, 0 for isotropic, 1 when
      every contact is parallel;
    * ``length_m`` and ``count``.

    Top-level ``axial_enrichment`` = fraction_within(failed) / fraction_within(all): how
    much more of the failed length is near-axial than chance. Groups with no length have
    NaN statistics.
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    ang = line_angles(g.tangent, axis_angle_deg)
    edges = np.arange(0.0, 90.0 + 0.5 * bin_width_deg, float(bin_width_deg))
    edges[-1] = 90.0
    out = {"axis_angle_deg": float(axis_angle_deg), "bin_edges_deg": edges, "within_deg": float(within_deg)}
    groups = {k: _mask(s, k) for k in ("failed", "tension", "shear")}
    groups["all"] = np.ones(len(g), bool)
    for name, m in groups.items():
        a, w = np.abs(ang[m]), g.length[m]
        tot = float(w.sum())
        h, _ = np.histogram(a, bins=edges, weights=w)
        dom, aniso = _principal(ang[m], w)
        out[name] = {"histogram": h / tot if tot > 0 else np.full(len(h), np.nan),
                     "fraction_within": float(w[a <= within_deg + 1e-9].sum() / tot) if tot > 0 else float("nan"),
                     "dominant_angle_deg": dom, "anisotropy": aniso, "length_m": tot, "count": int(m.sum())}
    fa, fr = out["all"]["fraction_within"], out["failed"]["fraction_within"]
    out["axial_enrichment"] = fr / fa if fa > 0 else float("nan")
    return out


def load_path_by_orientation(geom, state, normal_stress, axis_angle_deg=90.0, bin_width_deg=15.0,
                             positions=None) -> dict:
    """Which contacts still carry the load: per bin of |line angle from the loading axis|
    (0 = parallel to the load, 90 = across it), the intact length fraction and the
    length-weighted mean normal stress of the intact and of the failed sub-contacts
    (Pa, tension positive).

    A specimen whose contacts near the load direction have all failed while those across it
    are intact and carry several times the applied stress has split into columns: with
    Mohr-Coulomb contacts a contact across the load sees |tau| / sigma_n well below
    tan(phi) and cannot fail, so only buckling or sliding of the columns can end the test
    (``locked_columns`` is the bins' contrast: intact fraction across the load
    (|angle| >= 60) over that along it (|angle| <= 30)).
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    sn = np.asarray(normal_stress, float).ravel()
    if len(sn) != len(g):
        raise ValueError(f"normal_stress has {len(sn)} entries for {len(g)} sub-contacts")
    a = np.abs(line_angles(g.tangent, axis_angle_deg))
    edges = np.arange(0.0, 90.0 + 0.5 * bin_width_deg, float(bin_width_deg))
    edges[-1] = 90.0 + 1e-9
    intact = s == 0
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (a >= lo) & (a < hi)
        w = g.length[m]
        wi, wf = g.length[m & intact], g.length[m & ~intact]
        rows.append({"angle_from_deg": float(lo), "angle_to_deg": float(min(hi, 90.0)), "length_m": float(w.sum()),
                     "intact_fraction": float(wi.sum() / w.sum()) if w.sum() > 0 else float("nan"),
                     "intact_normal_stress_pa": float(np.sum(sn[m & intact] * wi) / wi.sum()) if wi.sum() > 0
                     else float("nan"),
                     "failed_normal_stress_pa": float(np.sum(sn[m & ~intact] * wf) / wf.sum()) if wf.sum() > 0
                     else float("nan")})

    def frac(sel):
        w = g.length[sel]
        return float(g.length[sel & intact].sum() / w.sum()) if w.sum() > 0 else float("nan")
    along, across = frac(a <= 30.0), frac(a >= 60.0)
    return {"axis_angle_deg": float(axis_angle_deg), "bins": rows, "intact_fraction_along": along,
            "intact_fraction_across": across,
            "locked_columns": across / along if along > 0 else float("inf")}


# ---------------------------------------------------------------- Brazilian
def crack_distance_from_diameter(geom, state, axis_angle_deg=90.0, centre=(0.0, 0.0), radius=None,
                                 mode="failed", positions=None) -> dict:
    """Distance of the failed contacts from the loading diameter, over the radius.

    The loading diameter is the line through ``centre`` along the loading axis. For each
    sub-contact d = |(p - centre) x e_axis| / R, R = ``radius`` (default: the specimen's
    ``diameter_m`` / 2 for an Assembly of a disc, else the largest |p - centre|).
    Returns ``mean`` (length-weighted mean of d over the failed contacts; the diametral
    split of a Brazilian disc gives a small value), ``median`` (length-weighted), the same
    mean over ``all`` contacts (what failures spread at random would give; 4/(3 pi) for a
    uniformly filled disc), ``ratio`` = mean / all, ``radius_m`` and ``failed_length_m``.
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    c = np.asarray(centre, float)
    if radius is None:
        size = getattr(getattr(geom, "specimen", None), "size", {}) or {}
        radius = 0.5 * size["diameter_m"] if "diameter_m" in size else float(np.max(np.hypot(*(g.position - c).T)))
    R = float(radius)
    if not R > 0:
        raise ValueError(f"radius must be positive, got {radius!r}")
    e = _unit(axis_angle_deg)
    r = g.position - c
    d = np.abs(r[:, 0] * e[1] - r[:, 1] * e[0]) / R
    m = _mask(s, mode)
    w = g.length[m]
    tot = float(w.sum())
    mean_all = float(np.sum(g.length * d) / g.length.sum()) if g.length.sum() > 0 else float("nan")
    mean = float(np.sum(w * d[m]) / tot) if tot > 0 else float("nan")
    return {"mean": mean, "median": _weighted_median(d[m], w), "all": mean_all,
            "ratio": mean / mean_all if mean_all > 0 else float("nan"), "radius_m": R, "failed_length_m": tot,
            "count": int(m.sum())}


def _weighted_median(x, w):
    x, w = np.asarray(x, float), np.asarray(w, float)
    if len(x) == 0 or not w.sum() > 0:
        return float("nan")
    o = np.argsort(x, kind="stable")
    cw = np.cumsum(w[o])
    return float(x[o][np.searchsorted(cw, 0.5 * cw[-1])])


# ---------------------------------------------------------------- CSTBD notch
def _notch_frame(notch_centre, length, theta_deg):
    """Unit vector along the notch (d), its normal and half length a; tips at c +- a d.

    Same convention as ``geometry.cut_notch``: theta from the y axis, counter-clockwise,
    d = (-sin theta, cos theta)."""
    th = math.radians(float(theta_deg))
    d = np.array([-math.sin(th), math.cos(th)])
    nrm = np.array([d[1], -d[0]])
    a = 0.5 * float(length)
    if not a > 0:
        raise ValueError(f"notch length must be positive, got {length!r}")
    return np.asarray(notch_centre, float), d, nrm, a


def mts_kink_angle_deg(k_i, k_ii, closed_crack="zero"):
    """Crack initiation (kink) angle of the maximum tangential stress criterion (deg).

    The angle theta_0 from the crack's own continuation at which the tangential stress at
    the tip is largest: K_I sin theta_0 + K_II (3 cos theta_0 - 1) = 0, i.e.
    theta_0 = 2 atan[(K_I - sqrt(K_I^2 + 8 K_II^2)) / (4 K_II)] (Erdogan and Sih 1963).
    Pure Mode I gives 0, pure Mode II -70.53 deg (sign opposite to K_II). A negative K_I
    (closed crack, e.g. a CSTBD notch steeper than the pure Mode-II angle) is taken as 0
    with ``closed_crack="zero"`` (faces in contact, friction neglected: the wing-crack
    initiation angle of 70.5 deg); ``closed_crack="formula"`` uses it as it is.
    """
    ki, kii = float(k_i), float(k_ii)
    if closed_crack == "zero":
        ki = max(ki, 0.0)
    elif closed_crack != "formula":
        raise ValueError(f"closed_crack must be 'zero' or 'formula', got {closed_crack!r}")
    if abs(kii) <= 1e-9 * abs(float(k_i)):  # K_II is round-off (e.g. theta = 90 deg): none
        kii = 0.0
    if kii == 0.0:
        return 0.0 if ki > 0 else float("nan")
    return math.degrees(2.0 * math.atan((ki - math.sqrt(ki * ki + 8.0 * kii * kii)) / (4.0 * kii)))


def notch_tip_crack_angle(geom, state, notch_centre, length, theta_deg, radius=None, axis_angle_deg=90.0,
                          mode="failed", positions=None) -> dict:
    """Direction in which the cracks leave each notch tip.

    The notch of ``length`` 2a through ``notch_centre`` at ``theta_deg`` (from the y axis,
    counter-clockwise, as ``geometry.cut_notch``) has tips T+ = c + a d and T- = c - a d,
    d = (-sin theta, cos theta); the outward continuation of the notch is +d at T+ and -d
    at T-. For each tip, the failed sub-contacts p with 0 < |p - T| <= ``radius`` (default
    0.4 a) are the crack near the tip. Its direction is the principal axis of their
    positions (eigenvector of the largest eigenvalue of the length-weighted second moment
    about their centroid mu), directed away from the tip (towards mu): the local direction
    of the crack path. Per tip:

    * ``kink_angle_deg``: angle from the outward notch continuation to that direction,
      counter-clockwise, (-180, 180] (0: the crack continues the notch; compare with
      ``mts_kink_angle_deg``, whose sign convention it shares: a kink to the clockwise side
      is negative). Both tips of a point-symmetric pattern give the same signed value;
    * ``linearity`` = (l1 - l2)/(l1 + l2) of the second moment: 1 for collinear failures,
      0 for a round cloud (then the direction means little). NaN, like the angle, with fewer
      than two distinct positions;
    * ``angle_from_axis_deg``: that direction's line from the loading axis, (-90, 90];
    * ``ray_kink_angle_deg`` and ``coherence``: the alternative that assumes the crack
      starts at the tip: the direction of the length-weighted resultant of the unit vectors
      (p - T)/|p - T|, and |resultant| / failed length (1: all on one ray from the tip).
      Failures on the notch flanks just behind a blunt (grain-scale) tip pull this ray
      backwards, so it is the secondary measure;
    * ``tip``, ``count``, ``length_m``.

    The top level has ``mean_abs_kink_deg`` and ``mean_kink_deg`` (length-weighted over
    the tips with a direction; a symmetric pattern has both equal in magnitude, while tips
    disagreeing in sign make the signed mean small) and the parameters used. NaN where no
    tip has a direction.
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    c, d, _, a = _notch_frame(notch_centre, length, theta_deg)
    rad = 0.4 * a if radius is None else float(radius)
    m = _mask(s, mode)
    nan = float("nan")
    tips = []
    for sign in (+1, -1):
        T = c + sign * a * d
        base = math.degrees(math.atan2(sign * d[1], sign * d[0]))
        v = g.position - T
        r = np.hypot(v[:, 0], v[:, 1])
        sel = m & (r <= rad) & (r > 0)
        w = g.length[sel]
        tot = float(w.sum())
        rec = {"tip": T, "count": int(sel.sum()), "length_m": tot, "kink_angle_deg": nan, "linearity": nan,
               "angle_from_axis_deg": nan, "ray_kink_angle_deg": nan, "coherence": nan}
        if tot > 0:
            res = (w[:, None] * (v[sel] / r[sel, None])).sum(0)
            rec.update(ray_kink_angle_deg=float(_wrap(math.degrees(math.atan2(res[1], res[0])) - base, 180.0)),
                       coherence=float(np.hypot(*res) / tot))
            P = g.position[sel]
            mu = (w[:, None] * P).sum(0) / tot
            Q = P - mu
            lam, vec = np.linalg.eigh(np.einsum("k,ki,kj->ij", w, Q, Q))
            if lam[1] > 1e-12 * float(np.sum(w * r[sel] ** 2)):
                e1 = vec[:, 1] if vec[:, 1] @ (mu - T) >= 0 else -vec[:, 1]
                ang = math.degrees(math.atan2(e1[1], e1[0]))
                rec.update(kink_angle_deg=float(_wrap(ang - base, 180.0)),
                           angle_from_axis_deg=float(_wrap(ang - axis_angle_deg, 90.0)),
                           linearity=float((lam[1] - lam[0]) / (lam[1] + lam[0])))
        tips.append(rec)
    ok = [t for t in tips if np.isfinite(t["kink_angle_deg"])]
    ww = np.array([t["length_m"] for t in ok])
    kk = np.array([t["kink_angle_deg"] for t in ok])
    mean_abs = float(np.sum(ww * np.abs(kk)) / ww.sum()) if len(ok) else nan
    mean = float(np.sum(ww * kk) / ww.sum()) if len(ok) else nan
    return {"tips": tips, "mean_abs_kink_deg": mean_abs, "mean_kink_deg": mean, "radius_m": rad,
            "half_length_m": a, "theta_deg": float(theta_deg)}


def failed_clusters(points, link) -> np.ndarray:
    """Single-linkage clusters: label per point, points closer than ``link`` share a label."""
    from scipy.spatial import cKDTree
    p = np.asarray(points, float).reshape(-1, 2)
    n = len(p)
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    if n > 1:
        for i, j in cKDTree(p).query_pairs(float(link), output_type="ndarray"):
            ri, rj = find(i), find(j)
            if ri != rj:
                parent[max(ri, rj)] = min(ri, rj)
    roots = np.array([find(i) for i in range(n)], dtype=np.int64)
    _, labels = np.unique(roots, return_inverse=True)
    return labels


def crack_notch_intersection(geom, state, notch_centre, length, theta_deg, radius=None, band=None, link=None,
                             reach=None, mode="failed", positions=None) -> dict:
    """Where the cracks running away from the notch meet it, as |s| / a.

    Coordinates: s along the notch from its centre (tips at s = +-a), n across it. The
    *notch band* holds the points within ``band`` (default 0.2 a) of the notch segment
    (distance hypot(n, max(|s| - a, 0))). The failed sub-contacts are grouped into
    single-linkage clusters (``link``, default the larger of the band and 1.5 mean grain
    edges, ``ContactGeometry.edge_length_m``, so that a zig-zag crack along grain edges
    stays one cluster); a cluster is a *crack from the
    notch* when it has failed contacts inside the band and reaches farther than ``reach``
    from the notch segment (default 0.5 (R - a), R = ``radius``, default the specimen's
    radius or the largest |p - c|): tip damage that goes nowhere is left out. Each crack's
    in-band contacts on each half of the notch (s > 0, s < 0) give one intersection, the
    length-weighted mean of |s| / a over them (about 1 where the crack starts at a tip,
    up to 1 + band/a just beyond it, 0 at the centre).

    Returns ``intersections`` (list of {s_over_a (signed), abs_s_over_a, side (+1: n > 0),
    length_m (in-band failed length), cluster}), ``mean_abs_s_over_a`` (weighted by the
    in-band length), ``n_cracks`` and the parameters. NaN when no crack reaches the notch.
    """
    g = contact_geometry(geom, positions)
    s_ = _state(state, len(g))
    c, d, nrm, a = _notch_frame(notch_centre, length, theta_deg)
    if radius is None:
        size = getattr(getattr(geom, "specimen", None), "size", {}) or {}
        radius = 0.5 * size["diameter_m"] if "diameter_m" in size else float(np.max(np.hypot(*(g.position - c).T)))
    R = float(radius)
    bw = 0.2 * a if band is None else float(band)
    lk = max(bw, 1.5 * (g.edge_length_m or 0.0)) if link is None else float(link)
    rch = 0.5 * max(R - a, 0.0) if reach is None else float(reach)
    m = np.nonzero(_mask(s_, mode))[0]
    res = {"intersections": [], "mean_abs_s_over_a": float("nan"), "n_cracks": 0, "band_m": bw, "link_m": lk,
           "reach_m": rch, "half_length_m": a, "theta_deg": float(theta_deg)}
    if len(m) == 0:
        return res
    v = g.position[m] - c
    s, n = v @ d, v @ nrm
    dist = np.hypot(n, np.maximum(np.abs(s) - a, 0.0))
    w = g.length[m]
    labels = failed_clusters(g.position[m], lk)
    cracks = set()
    for lab in np.unique(labels):
        k = labels == lab
        inb = k & (dist <= bw)
        if not inb.any() or dist[k].max() <= rch:
            continue
        for half in (+1, -1):
            sel = inb & ((s > 0) if half > 0 else (s <= 0))
            tot = float(w[sel].sum())
            if tot <= 0:
                continue
            cracks.add(int(lab))
            sm = float(np.sum(w[sel] * s[sel]) / tot) / a
            sa = float(np.sum(w[sel] * np.abs(s[sel])) / tot) / a
            side = float(np.sign(np.sum(w[sel] * n[sel])) or 1.0)
            res["intersections"].append({"s_over_a": sm, "abs_s_over_a": sa, "side": side, "length_m": tot,
                                         "cluster": int(lab)})
    if res["intersections"]:
        L = np.array([x["length_m"] for x in res["intersections"]])
        A = np.array([x["abs_s_over_a"] for x in res["intersections"]])
        res["mean_abs_s_over_a"] = float(np.sum(L * A) / L.sum())
    res["n_cracks"] = len(cracks)
    return res


# ---------------------------------------------------------------- shear bands (UCS)
def _best_window(q, w, width):
    """Largest sum of w over q in a window [q0, q0 + width]; returns (sum, q0)."""
    if len(q) == 0:
        return 0.0, float("nan")
    o = np.argsort(q, kind="stable")
    qs, ws = q[o], w[o]
    cs = np.concatenate([[0.0], np.cumsum(ws)])
    j = np.searchsorted(qs, qs + width * (1 + 1e-12) + 1e-15, side="right")
    tot = cs[j] - cs[np.arange(len(qs))]
    i = int(np.argmax(tot))
    return float(tot[i]), float(qs[i])


def shear_band(geom, state, axis_angle_deg=90.0, half_width=None, angles_deg=None, axial_below_deg=15.0,
               inclined_range_deg=(15.0, 75.0), mode="failed", positions=None) -> dict:
    """Best straight band of failed contacts at every angle (a Hough-like search).

    A band is the strip of half-width ``half_width`` (default 0.1 x the extent of the
    contacts across the loading axis, i.e. a band 20 % of a UCS specimen's width) around a
    line at angle beta (deg, counter-clockwise from the loading axis) and offset q (its
    signed distance from the length-weighted centroid of all contacts, along the normal
    (-e_y, e_x) of the band direction e). For each beta in ``angles_deg`` (default -89..90 by
    1 deg) the position with the largest failed length inside is found exactly (sliding
    window over the sorted projections); the band's offset is then the length-weighted mean
    offset of the failed contacts inside it. Reported:

    * ``angles_deg``, ``fraction``: per angle, best in-band failed length / failed length;
    * ``best``, ``axial`` (best with |beta| < ``axial_below_deg``) and ``inclined`` (best
      with |beta| in ``inclined_range_deg``): {angle_deg, offset_m, fraction,
      all_fraction (the share of *all* contact length in that band, what failures spread at
      random would put there), enrichment = fraction / all_fraction};
    * ``inclined_over_axial``: inclined fraction / axial fraction (> 1: the failed length
      gathers more in an inclined band than in any near-axial one: a shear band).
    """
    g = contact_geometry(geom, positions)
    s = _state(state, len(g))
    e_ax = _unit(axis_angle_deg)
    centroid = (g.length[:, None] * g.position).sum(0) / max(g.length.sum(), 1e-300)
    r = g.position - centroid
    if half_width is None:
        across = r @ np.array([e_ax[1], -e_ax[0]])
        half_width = 0.1 * float(np.ptp(across)) if len(across) else 0.0
    hw = float(half_width)
    if not hw > 0:
        raise ValueError(f"half_width must be positive, got {half_width!r}")
    angles = np.arange(-89.0, 90.5, 1.0) if angles_deg is None else np.asarray(angles_deg, float).ravel()
    m = _mask(s, mode)
    w_f = g.length[m]
    tot_f, tot_all = float(w_f.sum()), float(g.length.sum())
    frac = np.full(len(angles), np.nan)
    starts = np.full(len(angles), np.nan)
    normals = []
    for k, b in enumerate(angles):
        e = _unit(axis_angle_deg + b)
        nb = np.array([-e[1], e[0]])
        normals.append(nb)
        best, q0 = _best_window((r @ nb)[m], w_f, 2.0 * hw)
        if tot_f > 0:
            frac[k], starts[k] = best / tot_f, q0
    out = {"angles_deg": angles, "fraction": frac, "half_width_m": hw, "failed_length_m": tot_f,
           "centroid_m": centroid}

    def describe(sel):
        if tot_f <= 0 or not np.any(sel):
            return {"angle_deg": float("nan"), "offset_m": float("nan"), "fraction": float("nan"),
                    "all_fraction": float("nan"), "enrichment": float("nan")}
        idx = np.nonzero(sel)[0]
        k = int(idx[np.argmax(frac[idx])])
        q = r @ normals[k]
        inside = (q >= starts[k]) & (q <= starts[k] + 2.0 * hw * (1 + 1e-12) + 1e-15)
        fin = inside & m
        offset = float(np.sum(g.length[fin] * q[fin]) / g.length[fin].sum())
        allf = float(g.length[inside].sum() / tot_all)
        return {"angle_deg": float(angles[k]), "offset_m": offset, "fraction": float(frac[k]),
                "all_fraction": allf, "enrichment": float(frac[k] / allf) if allf > 0 else float("nan")}

    ab = np.abs(angles)
    out["best"] = describe(np.ones(len(angles), bool))
    out["axial"] = describe(ab < axial_below_deg)
    out["inclined"] = describe((ab >= inclined_range_deg[0]) & (ab <= inclined_range_deg[1]))
    fa, fi = out["axial"]["fraction"], out["inclined"]["fraction"]
    out["inclined_over_axial"] = fi / fa if fa > 0 else float("nan")
    return out
