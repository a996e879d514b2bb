"""One-edged crack specimen under constant tension: lifetime (thesis Section 4.4, Tables 4.2 / 4.3,
Figs. 4.18-4.21).

Specimen (Section 4.4.2): a Coconino sandstone strip ``width_m`` W = 25 mm wide and
``height_m`` H = 50 mm long, with an open edge crack of length ``a0_m`` (a_m0) entering from
the left edge (x = 0) at mid-height y = H/2. A constant tensile stress ``stress_pa`` acts on the
top and on the bottom face (ends free to rotate, the load case of the Tada et al. Eq. 4.10
geometry factor); one corner node is held in x and y and the other bottom corner in y only,
which removes the rigid-body modes and carries no load (the two face tractions balance).

Construction (why two graded blocks, not a Voronoi tessellation). The potential crack path is
the straight ligament ``a0 <= x <= W`` on y = H/2, as in the thesis's Eq. 4.16 model (Fig. 4.18b):

* the strip is two grains, bottom and top, joined along y = H/2. Each grain is a continuum of
  constant-strain triangles (the zones share nodes, so the bulk cannot crack: Charles growth acts
  on contacts only, Section 4.2.1), on a mesh graded away from the crack line: rows of evenly
  spaced nodes whose spacing grows by ``mesh_growth`` per row from ``contact_length_m`` up to
  ``W/10``, zipped into triangles (built here; the rock preset's zone size is not used);
* the ligament carries one sub-contact per ``contact_length_m`` (h, default 0.1 mm = the segment
  ``a_mi - a_m(i-1)`` of the thesis's Eq. 4.16 sums; its UDEC model itself had Voronoi blocks of
  d1 = 2 mm and zones of d2 = 1.2 mm, so ~1 mm sub-contacts on a zig-zag path). The contact
  nodes sit at segment centres ``a0 + (i - 1/2) h`` with tributary length h, so sub-contact i
  is exactly the theory's segment i; the line nodes at x = a0 (crack tip) and x = W carry no
  contact. When ``(W - a0)/h`` is not whole, h is shortened to the nearest whole count
  (summary ``contact_length_used_m``);
* the crack faces ``0 <= x < a0`` are free surfaces (boundary tag ``crack``): a0 is open from
  the start, not a row of failed contacts.

Each line contact degrades by the Charles law of the preset set ``law`` (Eq. 4.3-4.7 as
reconstructed in SPEC-NOTES: K_I = s_i sqrt(pi a_i), s_i = F_n/(L_i - a_i)) from an initial
microcrack a_i0 = ``microcrack_ratio`` x h. The preset gives none for this geometry; the thesis
varies the mean a_i0 (0.27 mm in Fig. 4.21) without giving its contact length. The default
0.5 (a_i0 = h/2) is a round value, not a fit; the thesis-scaled 0.27 mm / 1.2 mm = 0.225 makes
the 0.1 mm line live ~1e4 times longer than the theory. The specimen fails when the crack has
run through: every line contact has failed. The lifetime is compared with
:func:`taichi_rock.theory.edge_crack_lifetime` for the same W, a0, stress, A_I, n_I, K_Ic:
piecewise with the thesis's 0.1 mm segments (= Tables 4.2 / 4.3) and exact quadrature.

What the comparison measures (defaults, Coconino Table 3.1 contacts; numbers measured, see
``scenarios.edge_crack_series``). The DEM does not solve Eq. 4.11; three things set its ratio
to the theory:

1. the compliant bonded interface (kn = 2.96e13 Pa/m, E'/kn ~ 2 mm) lets the crack open ahead
   of its geometric tip: the compliance-derived K of the specimen equals Eq. 4.10 at a crack
   ~0.57 mm longer (0.03 mm with kn x 10), so the DEM drives short cracks relatively harder;
2. the tip contact's nominal stress is 28.3 x that K (the same at every a0), and its own
   Charles law (K_i of a microcrack a_i0 in a 0.1 mm contact) takes ~4.5 x the theory's time
   per 0.1 mm segment at that K. This factor follows from a_i0 and h only and is steep: at
   a_m0 = 4.5 mm, a_i0/h = 0.4 gives 1e2 x theory, 0.6 gives 6e-3 x; h = 0.2 mm gives 0.015 x;
3. the tip contact fails at once when its stress reaches J_T = 16 MPa, i.e. at K ~ 0.55-0.57
   MPa m^0.5 instead of K_Ic = 0.592: the crack runs away early (7.4 mm instead of 8.48 mm at
   2 MPa), and at 5 MPa or more with a_m0 = 2.5 mm the strip breaks while the load is applied
   (lifetime 0, ``failed_on_loading``).

Only the error-controlled time stepping is practical for the long lifetimes (the Eq. 4.17
scheme, capped at dt_max = 100 s, would need ~1e5 creep steps for 1e7 s).

Conventions: SI units, tension positive, y up; grain 0 is the bottom block (contact side A).
"""
from __future__ import annotations

import math
import time

import numpy as np
from shapely.geometry import LineString

from taichi_rock import geometry, theory
from taichi_rock.creep import Creep, law_from_dict, run_to_failure
from taichi_rock.geometry.assembly import Assembly
from taichi_rock.geometry.topology import PINNED, Tessellation
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver

from .base import Option, Progress, Scenario

THESIS_SEGMENT_M = 1e-4  # Sec. 4.4.2: "the divided length interval is 0.1 mm" (Tables 4.2, 4.3)


# ---------------------------------------------------------------------------------------- mesh
def _row_levels(depth, h0, growth, h_max):
    """Distances 0 = d_0 < d_1 < ... < d_K = depth of the mesh rows from the crack line, spacing
    h0 * growth^k capped at h_max; the last spacing is stretched or merged to end at ``depth``."""
    d, step = [0.0], h0
    while d[-1] + step < depth - 0.5 * step:
        d.append(d[-1] + step)
        step = min(step * growth, h_max)
    d.append(depth)
    return np.asarray(d)


def _crack_face_x(a0, h):
    """x of the crack-face nodes 0 <= x <= a0, evenly spaced at about h (as the row below)."""
    return np.linspace(0.0, a0, max(1, int(round(a0 / h))) + 1)


def _zip_rows(lo, hi, x_lo, x_hi):
    """Triangles between two node rows spanning the same x range (both in increasing x).

    ``lo`` is the row nearer the crack line; with ``hi`` below it (bottom block) the triangles
    (lo_i, hi_j, lo_i+1) and (lo_i, hi_j, hi_j+1) are counter-clockwise. The front advances on
    the row whose next node has the smaller x, which keeps every triangle non-degenerate.
    """
    tris, i, j = [], 0, 0
    while i < len(lo) - 1 or j < len(hi) - 1:
        take_lo = j == len(hi) - 1 or (i < len(lo) - 1 and x_lo[i + 1] <= x_hi[j + 1])
        if take_lo:
            tris.append((lo[i], hi[j], lo[i + 1]))
            i += 1
        else:
            tris.append((lo[i], hi[j], hi[j + 1]))
            j += 1
    return tris


def edge_crack_assembly(rock, width_m, height_m, a0_m, contact_length_m, growth=1.3, seed=0) -> Assembly:
    """Two graded continuum blocks joined by a straight line of sub-contacts along the ligament
    ``a0 <= x <= W`` at y = H/2 (see the module docstring). Returns a plain-array Assembly."""
    W, H, a0 = float(width_m), float(height_m), float(a0_m)
    yc = 0.5 * H
    n_lig = max(1, int(round((W - a0) / contact_length_m)))
    h = (W - a0) / n_lig
    h_max = max(h, 0.1 * W)
    # the crack line: crack faces, the tip (x = a0), contact nodes at segment centres, x = W
    x_line = np.concatenate([_crack_face_x(a0, h)[:-1], [a0],
                             a0 + h * (np.arange(n_lig) + 0.5), [W]])
    levels = _row_levels(yc, h, growth, h_max)
    rows_x = [x_line]
    for k in range(1, len(levels)):
        sp = levels[k] - levels[k - 1]
        rows_x.append(np.linspace(0.0, W, max(2, int(math.ceil(W / sp - 1e-9))) + 1))

    node_ref, node_grain, zones, zone_grain, rings, line_nodes = [], [], [], [], [], []
    base = 0
    for g, sign in ((0, -1.0), (1, 1.0)):  # bottom block (below the line), top block
        ids = []
        for k, xs in enumerate(rows_x):
            y = yc + sign * levels[k]
            node_ref.append(np.column_stack([xs, np.full(len(xs), y)]))
            ids.append(base + np.arange(len(xs)))
            base += len(xs)
        node_grain.append(np.full(ids[-1][-1] + 1 - ids[0][0], g))
        for k in range(len(rows_x) - 1):
            t = np.asarray(_zip_rows(ids[k], ids[k + 1], rows_x[k], rows_x[k + 1]), dtype=np.int64)
            zones.append(t if g == 0 else t[:, [0, 2, 1]])  # mirrored block: flip to keep CCW
            zone_grain.append(np.full(len(t), g))
        line, far = ids[0], ids[-1]
        left = [r[0] for r in ids]
        right = [r[-1] for r in ids]
        if g == 0:  # CCW: bottom row left->right, right side up, line right->left, left side down
            ring = list(far) + right[::-1][1:] + list(line[::-1][1:]) + left[1:-1]
        else:       # CCW: line left->right, right side up, top row right->left, left side down
            ring = list(line) + right[1:] + list(far[::-1][1:]) + left[::-1][1:-1]
        rings.append(np.asarray(ring, dtype=np.int64))
        line_nodes.append(line)
    node_ref = np.vstack(node_ref)
    node_grain = np.concatenate(node_grain)
    zone_nodes = np.vstack(zones)
    zone_grain = np.concatenate(zone_grain)

    # sub-contacts: bottom node (A) to top node (B), ordered along A's CCW direction (-x), so
    # the contact normal (t_y, -t_x) points from A up into B and tension is positive
    bl, tl = line_nodes
    nf = len(x_line) - n_lig - 2  # index of the tip node x = a0 in the line row
    j = np.arange(nf + n_lig, nf, -1)  # contact nodes, decreasing x
    sc_a, sc_b = bl[j], tl[j]
    sc_prev, sc_next = bl[j + 1], bl[j - 1]
    n_sc = len(j)
    cp = rock.contact_for(0, 0)

    # free boundary segments, CCW around their grain; the crack faces carry the tag "crack"
    tags = ["bottom", "right", "crack", "left", "top"]
    segs, seg_tag = [], []
    for ring in rings:
        for k in range(len(ring)):
            u, v = ring[k], ring[(k + 1) % len(ring)]
            pu, pv = node_ref[u], node_ref[v]
            mid = 0.5 * (pu + pv)
            if abs(pu[1] - yc) < 1e-12 * H and abs(pv[1] - yc) < 1e-12 * H:
                if mid[0] > a0:
                    continue  # bonded ligament: the contacts, not a free surface
                tag = "crack"
            elif abs(mid[1]) < 1e-12 * H:
                tag = "bottom"
            elif abs(mid[1] - H) < 1e-12 * H:
                tag = "top"
            elif abs(mid[0] - W) < 1e-12 * W:
                tag = "right"
            else:
                tag = "left"
            segs.append((u, v))
            seg_tag.append(tags.index(tag))

    spec = geometry.rectangle(W, H)
    spec.features["crack"] = LineString([(0.0, yc), (a0, yc)])
    spec.kind = "edge_crack_strip"
    spec.size.update(crack_length_m=a0)
    V = np.array([[0, 0], [W, 0], [W, yc], [a0, yc], [0, yc], [0, yc], [W, H], [0, H]], float)
    tess = Tessellation(V, [np.array([0, 1, 2, 3, 4]), np.array([5, 3, 2, 6, 7])], np.full(8, PINNED, np.int8))
    ptr = np.concatenate([[0], np.cumsum([len(r) for r in rings])]).astype(np.int64)
    return Assembly(
        specimen=spec, rock=rock, tessellation=tess, node_ref=node_ref, node_grain=node_grain,
        zone_nodes=zone_nodes, zone_grain=zone_grain, grain_mineral=np.zeros(2, np.int64),
        grain_ring_ptr=ptr, grain_ring_nodes=np.concatenate(rings),
        sc_a=sc_a, sc_b=sc_b, sc_prev=sc_prev, sc_next=sc_next, sc_length=np.full(n_sc, h),
        sc_type=np.zeros(n_sc, np.int64), sc_edge=np.zeros(n_sc, np.int64),
        sc_grains=np.tile([0, 1], (n_sc, 1)), type_minerals=np.zeros((1, 2), np.int64), type_params=[cp],
        seg_nodes=np.asarray(segs, dtype=np.int64), seg_tag=np.asarray(seg_tag, dtype=np.int64), tags=tags,
        seed=seed, info={"zone_edge_m": None, "contact_length_m": h, "mesh_growth": growth,
                         "contact_x_m": node_ref[sc_a, 0]})


# ---------------------------------------------------------------------------------------- scenario
class EdgeCrack(Scenario):
    name = "edge-crack"
    description = "one-edged crack strip under constant tension: lifetime vs theory (Sec. 4.4, Tables 4.2/4.3)"
    options = {
        "width_m": Option(0.025, "specimen width W (the crack line runs across it)", 0, None, lo_open=True,
                          unit="m"),
        "height_m": Option(0.05, "specimen length H (loaded faces at y = 0 and y = H)", 0, None, lo_open=True,
                           unit="m"),
        "a0_m": Option(0.0025, "initial (macroscopic) edge crack length a_m0, open; 0 < a0 < W", 0, None,
                       lo_open=True, unit="m"),
        "stress_pa": Option(2e6, "constant tensile stress on the top and bottom faces", 0, None, lo_open=True,
                            unit="Pa"),
        "law": Option("edge-crack", "subcritical parameter set of the rock preset"),
        "contact_length_m": Option(1e-4, "sub-contact length h along the ligament (default: the 0.1 mm "
                                   "segment of Eq. 4.16)", 0, None, lo_open=True, unit="m"),
        "microcrack_ratio": Option(0.5, "initial microcrack a_i0 / h in every line contact (not in the thesis "
                                   "for this geometry; see the module docstring)", 0, 1, lo_open=True, hi_open=True),
        "mesh_growth": Option(1.3, "growth factor per row of the mesh spacing away from the crack line", 1.05, 2),
        "scheme": Option("error-controlled", "time-step scheme: error-controlled or thesis (Eq. 4.17)"),
        "t_max_s": Option(1e13, "time limit; a run reaching it is censored", 0, None, lo_open=True, unit="s"),
        "dt_min_s": Option(1e-5, "Eq. 4.17: minimum time step", 0, None, lo_open=True, unit="s"),
        "dt_max_s": Option(1e2, "Eq. 4.17: maximum time step", 0, None, lo_open=True, unit="s"),
        "relax_ratio": Option(1e-5, "unbalanced force ratio that ends each mechanical relaxation", 0, 1,
                              lo_open=True, hi_open=True),
        "relax_steps": Option(20000, "most mechanical steps per relaxation (a creep step needs ~3000-4000; "
                              "the one in which the crack runs away needs ~10000)", 1, None),
    }

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.check_geometry()

    def check_geometry(self):
        o = self.opts
        W, H, a0, h = o["width_m"], o["height_m"], o["a0_m"], o["contact_length_m"]
        if a0 >= W:
            raise ParameterError(f"option a0_m = {a0:g} m must be shorter than the width width_m = {W:g} m "
                                 f"(valid: 0 < a0_m < width_m)")
        if h > 0.5 * (W - a0):
            raise ParameterError(f"option contact_length_m = {h:g} m is too long for the ligament W - a0 = "
                                 f"{W - a0:g} m (valid: <= half of it)")
        if H < 2 * h:
            raise ParameterError(f"option height_m = {H:g} m must be at least two contact lengths ({2 * h:g} m)")
        if o["scheme"] not in ("error-controlled", "thesis"):
            raise ParameterError(f"option scheme = {o['scheme']!r}; valid: error-controlled, thesis")

    def law(self, contact_length_m):
        sets = self.rock.subcritical
        name = self.opts["law"]
        if name not in sets:
            raise ParameterError(f"option law = {name!r}: rock {self.rock.name!r} has subcritical sets "
                                 f"{sorted(sets)}")
        d = dict(sets[name])
        if d.get("law") != "charles":
            raise ParameterError(f"option law = {name!r} is a {d.get('law')!r} set; the edge-crack theory "
                                 "(Eq. 4.10-4.16) is for the Charles law")
        d.pop("initial_crack_ratio_C", None)  # a straight line of equal contacts: one fixed microcrack
        d["initial_crack_length_m"] = self.opts["microcrack_ratio"] * contact_length_m
        return law_from_dict(d)

    def theory(self, law) -> dict:
        """Eq. 4.10-4.16 lifetimes for this specimen and law (s), and the critical crack length (m)."""
        o = self.opts
        args = (o["stress_pa"], o["a0_m"], o["width_m"], law.A_I_m_per_s, law.n_I, law.K_Ic_pa_sqrt_m)
        try:
            theory.edge_crack_critical_length(o["stress_pa"], o["width_m"], law.K_Ic_pa_sqrt_m)
        except ValueError as e:  # K_I never reaches K_Ic: no finite theoretical lifetime to compare with
            raise ParameterError(f"option stress_pa: {e}") from None
        return {"theory_lifetime_s_piecewise": theory.edge_crack_lifetime(*args, method="piecewise",
                                                                          segment_m=THESIS_SEGMENT_M),
                "theory_lifetime_s_exact": theory.edge_crack_lifetime(*args, method="exact"),
                "theory_critical_crack_length_m": theory.edge_crack_critical_length(
                    o["stress_pa"], o["width_m"], law.K_Ic_pa_sqrt_m),
                "theory_geometry_factor_Y0": theory.edge_crack_geometry_factor(o["a0_m"], o["width_m"]),
                "theory_k_i_at_a0_pa_sqrt_m": theory.edge_crack_stress_intensity(o["stress_pa"], o["a0_m"],
                                                                                o["width_m"])}

    def build(self):
        o = self.opts
        asm = edge_crack_assembly(self.rock, o["width_m"], o["height_m"], o["a0_m"], o["contact_length_m"],
                                  o["mesh_growth"], self.seed)
        bottom = asm.nodes_tagged("bottom")
        xb = asm.node_ref[bottom, 0]
        fixed = {int(bottom[np.argmin(xb)]): 3, int(bottom[np.argmax(xb)]): 2}
        return asm, Loading(pressures={"top": 0.0, "bottom": 0.0}, fixed=fixed)

    def apply(self, model, fraction):
        for face in ("top", "bottom"):
            model.set_pressure(face, -self.opts["stress_pa"] * fraction)  # pressure < 0 pulls

    def crack_tip(self, model):
        """(x of the crack tip, index of the first intact line contact or -1): the tip is a0 plus
        the run of failed line contacts next to it (m)."""
        asm = model.assembly
        order = np.argsort(asm.info["contact_x_m"])
        failed = model.contact_states()[order] != 0
        run = int(np.argmin(failed)) if not failed.all() else len(order)
        first = int(order[run]) if run < len(order) else -1
        return self.opts["a0_m"] + run * asm.info["contact_length_m"], first

    def run(self, out=None, progress=True):
        self.init_runtime()
        t0 = time.time()
        o = self.opts
        asm, loading = self.build()
        h = asm.info["contact_length_m"]
        law = self.law(h)
        th = self.theory(law)
        model = Model(asm, loading, self.settings)
        solver = Solver(model)
        for k in range(1, 11):  # apply the load gradually (no dynamic overshoot), then hold it
            self.apply(model, k / 10)
            solver.relax(1e-4, 2000)
        solver.relax(o["relax_ratio"], o["relax_steps"])
        failed_on_loading = model.failed_counts()["intact"] < model.C
        tip_x, first = self.crack_tip(model)
        k0 = th["theory_k_i_at_a0_pa_sqrt_m"]
        tip_stress0 = float(model.sn.to_numpy()[first]) if first >= 0 else math.nan
        creep = Creep(model, law, seed=self.seed)
        rows = {"time_s": [], "failed_tension": [], "failed_shear": [], "crack_length_m": [],
                "tip_contact_stress_pa": [], "tip_contact_crack_ratio": []}
        prog = Progress(progress)
        t_ref = th["theory_lifetime_s_exact"]

        def record(s, c, loop=None):
            fc = model.failed_counts()
            x, first = self.crack_tip(model)
            rows["time_s"].append(c.time)
            rows["failed_tension"].append(fc["tension"])
            rows["failed_shear"].append(fc["shear"])
            rows["crack_length_m"].append(x)
            rows["tip_contact_stress_pa"].append(float(model.sn[first]) if first >= 0 else 0.0)
            rows["tip_contact_crack_ratio"].append(float(c.a[first]) / h if first >= 0 else 1.0)
            prog.update(f"{self.name} t = {c.time:.3e} s (theory {t_ref:.3e} s)  crack {x * 1e3:.2f} mm, "
                        f"failed {fc['tension'] + fc['shear']}/{model.C}", min(1.0, c.time / max(t_ref, 1e-300)))

        record(solver, creep)
        res = run_to_failure(solver, creep, lambda s, c: model.failed_counts()["intact"] == 0, o["t_max_s"],
                             scheme=o["scheme"], relax_ratio=o["relax_ratio"], relax_steps=o["relax_steps"],
                             dt_min=o["dt_min_s"], dt_max=o["dt_max_s"], on_step=record)
        record(solver, creep)
        prog.done()
        t_sim = res["lifetime_s"]
        a_run = [a for a in rows["crack_length_m"] if a < o["width_m"] - 0.5 * h]
        t_ex, t_pw = th["theory_lifetime_s_exact"], th["theory_lifetime_s_piecewise"]
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, **asm.summary(),
                   "options": o, "stress_pa": o["stress_pa"], "a0_m": o["a0_m"], "width_m": o["width_m"],
                   "contact_length_used_m": h, "n_line_contacts": model.C,
                   "initial_microcrack_m": law.initial_crack_length_m, "law": law.law,
                   "law_parameters": {k: getattr(law, k) for k in law.__dataclass_fields__},
                   **res, "failed_on_loading": bool(failed_on_loading), **th,
                   "sim_over_theory": t_sim / t_ex if t_ex > 0 else math.nan,
                   "sim_over_theory_piecewise": t_sim / t_pw if t_pw > 0 else math.nan,
                   # diagnostics: stress concentration at the tip contact, and where the crack ran away
                   "tip_contact_stress_at_start_pa": tip_stress0,
                   "tip_stress_over_k_at_start_per_sqrt_m": tip_stress0 / k0,
                   "sim_last_stable_crack_length_m": max(a_run) if a_run else math.nan,
                   "failed_contacts": model.failed_counts(), "wall_time_s": time.time() - t0}
        self.model, self.solver, self.creep, self.assembly, self.curves = model, solver, creep, asm, rows
        if out is not None:
            self.write(out, summary, rows)
        return summary
