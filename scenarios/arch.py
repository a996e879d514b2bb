"""Landscape arch: factor of safety by strength reduction and lifetime by subcritical crack
growth of a sandstone arch under its own weight (thesis Section 5.2, Figs. 5.1-5.3).

Geometry (Sec. 5.2.1: "132 m long ... maximum height of 28 m", the outline of Stevens 1985
is not in the text). The default outline is parametric, in metres, x along the ground, y up:

* two **feet** (abutments) stand on the ground y = 0: ``[0, foot_width_m]`` and
  ``[span_m - foot_width_m, span_m]``; their outer faces are vertical, ``end_height_m`` high;
* the **extrados** (upper surface) is the parabola from (0, end_height_m) through the crown
  top (span_m / 2, height_m) to (span_m, end_height_m);
* the **intrados** (underside) is the parabola from (foot_width_m, spring_height_m) through
  (span_m / 2, height_m - crown_thickness_m) to (span_m - foot_width_m, spring_height_m); with
  ``spring_height_m`` > 0 the feet's inner faces rise vertically from the ground to that
  springing height, so the arch is a flatter ribbon on two abutments that carries more of its
  weight in bending (0: the intrados meets the ground, a near-funicular arch).

Defaults: crown 6 m (the thesis's "about 4 blocks" of 1.5 m across the thinnest section),
feet 20 m, outer faces 20 m, springing 17 m: a ribbon on two abutments like the Landscape
Arch of the thesis's Fig. 5.1 (photograph). Sessions before 18 used the near-funicular
``spring_height_m = 0, end_height_m = 14``; docs/arch.md compares the two.

``outline_csv`` replaces it by a user outline: a CSV of x,y points in m (one vertex a line,
an optional header line, the closing point may be repeated); it must be a simple polygon
of at least 3 points with at least one horizontal edge on its lowest y (the supports).

Supports: every node on the boundary edges that lie on the lowest y of the outline (the
feet's ground faces) is fixed in x and y (``Loading.fixed`` mask 3: velocity held at 0, the
support supplies the reaction). Gravity g = ``gravity_m_s2`` (9.81) downwards acts on the
real nodal masses (density of the preset, 2450 kg/m^3 for ``coconino``); the solver's mass
scaling makes the relaxation quasi-static. The gravity is ramped in ``gravity_increments``
steps with mechanical equilibrium (unbalanced force ratio ``equilibrium_ratio``) after each.

Resolution: 'thesis' is the arch's own (Sec. 5.2.1: grains of 1.5 m average edge, zones of
0.465 m), not the lab preset's 2 mm; 'coarse' 3 m grains with fan zones; 'fine' 0.75 m grains
and 0.2325 m zones; a number is a grain edge in m (fan zones).

Modes (option ``mode``; CLI ``--srm``, ``--lifetime``):

**srm** (Sec. 5.2.2): strength reduction. The gravity-equilibrated state of the unreduced arch
is kept in memory; each trial restores it (trials are independent) and divides the peak and
residual tensile strength, cohesion and tan(friction angle) of every sub-contact by the trial
factor F (J_T/F, J_C/F, tan(phi)/F), then relaxes under gravity for at most N steps.
*Failure criterion*: the trial has failed if it does not reach equilibrium (unbalanced force
ratio <= ``srm_equilibrium_ratio``, 1e-4, with no contact failing in the last 100 steps)
within N steps, or if a monitoring point moves more than ``srm_runaway_ratio`` x its
dead-weight displacement beyond the equilibrated state (a displacement run-away; checked
every 1000 steps). N is ``srm_steps``, or by default (``srm_steps`` = 0)
``srm_relaxation_times`` (2) x the steps the gravity equilibrium took, at least 100,000: a
trial near the factor of safety relaxes about as slowly as the first loading did, and a fixed
cap fails slow but stable trials on fine meshes (``srm_cap``). Search: F = ``srm_f_start``,
doubled while stable (up to ``srm_f_max``: then the factor of safety is only a lower bound,
``fos_censored``), then bisection of
[stable F, failed F] until its width is <= ``srm_tolerance``. ``factor_of_safety`` is the
bracket's midpoint; ``fos_bracket`` is [largest stable F, smallest failed F].
*Failure location*: the length-weighted centroid of the sub-contacts that failed during the
first failed trial (``failure_location``) and during the trial at the smallest failed F
(``critical_failure_location``); the VTU series holds every trial's final state (time
value = F), the one at the smallest failed F labelled "peak" so that ``taichi-rock render``
draws it as ``crack_pattern_peak.png``. curves.csv holds one row per trial.

**lifetime** (Sec. 5.2.3): Charles law set ``law`` of the preset (default ``arch-1``: A_I =
1e-4 m/s, n_I = 16, A_II = 0.121 m/s, n_II = 25, K_Ic = 0.592, K_IIc = 0.502 MPa m^0.5) with
initial cracks a_i0 ~ U(0, C L_i) (Sec. 4.2.1), C = 2 ``a0_mean_m`` / mean(L_i), so that the
*average* initial microcrack length is ``a0_mean_m`` whatever the resolution (thesis: 45.6,
22.8, 4.56, 2.28 mm; with the thesis's 0.465 m contacts these are C = 0.196 ... 0.0098).
Creep steps (``taichi_rock.creep``) alternate with relaxation under gravity until collapse
or ``t_max_s``. *Collapse criterion* (as ``scenarios.tunnel`` with the wall displacement
replaced by u_m, the largest displacement of the monitoring points since the start of
loading): after a creep step the relaxation does not settle within ``relax_steps`` and, continued
up to ``collapse_steps``, still not; the arch has collapsed if then u_m grew in that creep
step by more than ``collapse_ratio`` x u_m0 (the dead-weight value at the start of creep), or,
at any time, if u_m > ``collapse_displacement_ratio`` x u_m0 (run-away). Reaching ``t_max_s``
or ``max_creep_steps`` first gives a censored lifetime (a lower bound). Monitoring points:
the boundary nodes nearest the top of the outline at x = centre (crown top) and x = centre
-+ span/4 (quarter spans). curves.csv: time and the displacement magnitude of each monitoring point (the
thesis's Fig. 5.3b-d plots include the dead-weight part, ~0.0135 m). Checkpoint / resume as
``scenarios.creep`` (``CreepCheckpoints``).

Both modes report the gravity equilibrium: total weight, support reactions, the dead-weight
displacements, failed contacts under the own weight.
"""
import csv
import math
import pathlib
import time

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon

from taichi_rock import checkpoint, geometry
from taichi_rock.analysis.creep_stages import creep_stages, damage_index
from taichi_rock.creep import Creep, law_from_preset
from taichi_rock.geometry.shapes import Specimen
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver
from taichi_rock.srm import base_strengths, reduce_strengths, strength_reduction

from .base import Option, Progress, Scenario, grain_edge_from
from .creep import CreepCheckpoints, creep_to_failure, relax_or_run_away

MODES = ("srm", "lifetime")
# (grain edge d1, zone edge d2) in m; Sec. 5.2.1 for 'thesis'
ARCH_RESOLUTIONS = {"thesis": (1.5, 0.465), "coarse": (3.0, None), "fine": (0.75, 0.2325)}


# ------------------------------------------------------------------ outline
def parametric_outline(span_m, height_m, crown_thickness_m, foot_width_m, end_height_m, segment_m,
                       spring_height_m=0.0):
    """CCW vertices (n, 2) of the default arch outline (module docstring), curves sampled at
    about ``segment_m``."""
    L, H, t, w, he, hs = span_m, height_m, crown_thickness_m, foot_width_m, end_height_m, spring_height_m
    half = 0.5 * L
    n_e = max(16, int(math.ceil(L / segment_m)))
    n_i = max(8, int(math.ceil((L - 2 * w) / segment_m)))
    xe = np.linspace(L, 0.0, n_e + 1)  # extrados right to left (CCW after the ground)
    ye = extrados_height(L, H, he, xe)
    xi = np.linspace(w, L - w, n_i + 1)  # intrados left to right, seen from below
    yi = hs + (H - t - hs) * (1.0 - ((xi - half) / (half - w)) ** 2)
    # ground faces (0, 0)-(w, 0) and (L - w, 0)-(L, 0); the intrados starts and ends on them,
    # or, above the ground, on the feet's vertical inner faces
    face_l, face_r = ([(w, 0.0)], [(L - w, 0.0)]) if hs > 0 else (np.empty((0, 2)), np.empty((0, 2)))
    return np.vstack([[(0.0, 0.0)], face_l, np.column_stack([xi, yi]), face_r, [(L, 0.0)],
                      np.column_stack([xe, ye])])


def extrados_height(span_m, height_m, end_height_m, x):
    """Height of the parametric extrados at x (module docstring)."""
    half = 0.5 * span_m
    return height_m - (height_m - end_height_m) * ((x - half) / half) ** 2


def read_outline_csv(path) -> np.ndarray:
    """x, y vertices (m) from a CSV file: one point a line, an optional header line."""
    p = pathlib.Path(path)
    if not p.is_file():
        raise ParameterError(f"option outline_csv = {str(path)!r}: no such file (give a CSV of x,y points in m)")
    pts = []
    with open(p, newline="") as fh:
        for k, row in enumerate(csv.reader(fh), 1):
            cells = [c.strip() for c in row if c.strip()]
            if not cells or cells[0].startswith("#"):
                continue
            try:
                if len(cells) != 2:
                    raise ValueError
                x, y = float(cells[0]), float(cells[1])
            except ValueError:
                if not pts and k == 1:  # header line
                    continue
                raise ParameterError(f"option outline_csv = {str(path)!r}: line {k} is not 'x,y' (two numbers in m): "
                                     f"{','.join(row)!r}") from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ParameterError(f"option outline_csv = {str(path)!r}: line {k} has a non-finite coordinate")
            pts.append((x, y))
    pts = np.array(pts, float).reshape(-1, 2)
    if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]  # closing point repeated
    return pts


def arch_specimen(points, name="outline_csv") -> Specimen:
    """Specimen of an arch outline with a ``support`` feature: the edges on its lowest y.

    Raises ParameterError naming ``name`` for fewer than 3 distinct points, a self-
    intersecting or zero-area outline, or no horizontal edge on the lowest y."""
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(np.unique(pts, axis=0)) < 3:
        raise ParameterError(f"option {name}: the outline needs at least 3 distinct x,y points (got "
                             f"{len(np.unique(pts.reshape(-1, 2), axis=0)) if pts.size else 0})")
    ring = shapely.LinearRing(pts)
    poly = Polygon(pts)
    if not ring.is_simple or not poly.is_valid or poly.area <= 0:
        raise ParameterError(f"option {name}: the outline is self-intersecting or has zero area (valid: a simple "
                             f"polygon, vertices in order around it)")
    if not poly.exterior.is_ccw:
        pts = pts[::-1]
        poly = Polygon(pts)
    x0, y0, x1, y1 = poly.bounds
    tol = 1e-9 * max(x1 - x0, y1 - y0)
    nxt = np.roll(pts, -1, axis=0)
    ground = [LineString([p, q]) for p, q in zip(pts, nxt)
              if abs(p[1] - y0) <= tol and abs(q[1] - y0) <= tol and abs(q[0] - p[0]) > tol]
    if not ground:
        raise ParameterError(f"option {name}: the outline has no horizontal edge on its lowest y = {y0:g} m (the "
                             f"fixed supports stand there)")
    feats = {"support": MultiLineString(ground), "outer": poly.exterior}  # support first: it wins ties
    return Specimen(poly, feats, "arch", {"span_m": x1 - x0, "height_m": y1 - y0, "n_vertices": len(pts),
                                          "support_length_m": float(sum(g.length for g in ground))}, pinned=pts)


# ------------------------------------------------------------------ state helpers
def support_reaction(model, nodes) -> np.ndarray:
    """Total force (N/m) the supports exert on the arch at ``nodes``: the reaction that holds
    a fixed node is minus the net force on it (Solver.node)."""
    f = model.f.to_numpy()[: model.N]
    return -f[nodes].sum(axis=0)


def _below(name, value, bound_name, bound, closed=False):
    """ParameterError unless 0 < value < bound (<= with ``closed``), naming both options."""
    if not (0 < value < bound or (closed and value == bound)):
        raise ParameterError(f"option {name} = {value:g} m is outside its valid range (0, {bound_name} = {bound:g}"
                             f"{']' if closed else ')'} m")


class Arch(Scenario):
    name = "arch"
    modes = MODES  # the CLI's --srm / --lifetime set option mode
    description = ("sandstone landscape arch under its own weight: factor of safety by strength reduction (--srm), "
                   "lifetime by the Charles law (--lifetime) (Sec. 5.2)")
    options = {
        "mode": Option("srm", "srm (factor of safety) or lifetime (creep to collapse); CLI --srm / --lifetime"),
        "span_m": Option(132.0, "length of the arch over both feet (Sec. 5.2.1: 132 m)", 0, None, lo_open=True,
                         unit="m"),
        "height_m": Option(28.0, "maximum height, crown top above the ground (Sec. 5.2.1: 28 m), < span_m", 0,
                           None, lo_open=True, unit="m"),
        "crown_thickness_m": Option(6.0, "vertical thickness at the crown, < height_m (thesis: ~4 grains)", 0, None,
                                    lo_open=True, unit="m"),
        "foot_width_m": Option(20.0, "ground length of each foot (fixed support), < span_m / 2", 0, None,
                               lo_open=True, unit="m"),
        "end_height_m": Option(20.0, "height of the feet's vertical outer faces, <= height_m", 0, None,
                               lo_open=True, unit="m"),
        "spring_height_m": Option(17.0, "height where the intrados meets the feet's vertical inner faces, "
                                       "< height_m - crown_thickness_m and below the extrados there (0: on "
                                       "the ground)", 0, None, unit="m"),
        "outline_csv": Option("", "CSV of x,y outline points in m replacing the parametric shape"),
        "gravity_m_s2": Option(9.81, "gravitational acceleration, downwards", 0, None, lo_open=True, unit="m/s^2"),
        "gravity_increments": Option(1, "gravity ramp: increments, equilibrium after each", 1, None),
        "equilibrium_ratio": Option(1e-5, "equilibrium: unbalanced force ratio", 0, 1, lo_open=True),
        "gravity_steps": Option(400000, "gravity ramp: step cap per increment", 1, None),
        # strength reduction
        "srm_steps": Option(0, "SRM trial: steps to reach equilibrium, else failed; 0: srm_relaxation_times x "
                               "the steps the gravity equilibrium took (at least 100,000)", 0, None),
        "srm_relaxation_times": Option(2.0, "SRM trial cap with srm_steps = 0, in units of the gravity "
                                            "equilibrium's step count (the model's own relaxation time)", 0, None,
                                       lo_open=True),
        "srm_equilibrium_ratio": Option(1e-4, "SRM trial: unbalanced force ratio of equilibrium", 0, 1, lo_open=True),
        "srm_runaway_ratio": Option(5.0, "SRM trial failed: monitoring displacement beyond the equilibrated "
                                         "state / its dead-weight value", 0, None, lo_open=True),
        "srm_tolerance": Option(0.1, "SRM bisection: final width of [stable F, failed F]", 0, None, lo_open=True),
        "srm_f_start": Option(2.0, "SRM: first trial factor, doubled while stable", 1, None, lo_open=True),
        "srm_f_max": Option(64.0, "SRM: largest trial factor (beyond: FoS censored)", 1, None, lo_open=True),
        # lifetime
        "law": Option("arch-1", "Charles parameter set of the rock preset (its C is replaced via a0_mean_m)"),
        "law_overrides": Option("", "comma list param=value replacing parameters of the law set"),
        "a0_mean_m": Option(0.0456, "average initial microcrack length (thesis: 0.0456, 0.0228, 0.00456, 0.00228)",
                            0, None, lo_open=True, unit="m"),
        "t_max_s": Option(1e60, "time limit; a run reaching it is censored (a lower bound). Far beyond "
                           "engineering times on purpose: at low stress the laws give finite, geologic "
                           "lifetimes, and their order is what a comparison needs", 0, None, lo_open=True,
                           unit="s"),
        "scheme": Option("error-controlled", "time-step scheme: error-controlled or thesis (Eq. 4.17)"),
        "tolerance": Option(0.02, "error-controlled: largest RK4 step in ln(a)", 0, 1, lo_open=True, hi_open=True),
        "dt_min_s": Option(1e-5, "Eq. 4.17: minimum time step", 0, None, lo_open=True, unit="s"),
        "dt_max_s": Option(1e6, "Eq. 4.17: maximum time step (Sec. 5.2.1: 1e6 s)", 0, None, lo_open=True, unit="s"),
        "creep_equilibrium_ratio": Option(1e-4, "relaxation after a creep step: unbalanced force ratio", 0, 1,
                                          lo_open=True),
        "relax_steps": Option(20000, "relaxation after a creep step: step cap", 1, None),
        "collapse_steps": Option(40000, "further relaxation that decides whether the arch runs away", 0, None),
        "collapse_ratio": Option(0.2, "collapse: jump of u_m in one creep step / u_m at the start of creep", 0,
                                 None, lo_open=True),
        "collapse_displacement_ratio": Option(10.0, "collapse: u_m / u_m at the start of creep", 1, None,
                                              lo_open=True),
        "max_creep_steps": Option(3000, "cap on creep steps (then censored)", 1, None),
        "checkpoint_every_s": Option(60.0, "wall seconds between checkpoints (0: none)", 0, None, unit="s"),
        "resume": Option(False, "continue from OUT/checkpoint.npz"),
        "stop_after_creep_steps": Option(0, "checkpoint and stop after this many creep steps (0: run on)", 0, None),
    }
    curve_columns = ("time_s", "creep_step", "step", "crown_displacement_m", "quarter_left_displacement_m",
                     "quarter_right_displacement_m", "failed_tension", "failed_shear")
    trial_columns = ("trial", "trial_factor", "failed", "converged", "steps", "unbalanced_ratio",
                     "max_displacement_m", "crown_displacement_m", "monitor_increment_m", "new_failed_tension",
                     "new_failed_shear")

    def __init__(self, rock="coconino", **kw):
        super().__init__(rock=rock, **kw)
        o = self.opts
        if o["mode"] not in MODES:
            raise ParameterError(f"option mode = {o['mode']!r}; valid: {', '.join(MODES)} (CLI --srm, --lifetime)")
        if o["scheme"] not in ("error-controlled", "thesis"):
            raise ParameterError(f"option scheme = {o['scheme']!r}; valid: error-controlled, thesis")
        if o["resume"] and o["mode"] != "lifetime":
            raise ParameterError("option resume: only mode lifetime checkpoints (a strength reduction run restarts; "
                                 "it takes about a minute at resolution coarse)")
        if not o["srm_f_start"] <= o["srm_f_max"]:
            raise ParameterError(f"option srm_f_start = {o['srm_f_start']:g} is outside its valid range (1, "
                                 f"srm_f_max = {o['srm_f_max']:g}]")
        if not o["outline_csv"]:
            _below("height_m", o["height_m"], "span_m", o["span_m"])
            _below("crown_thickness_m", o["crown_thickness_m"], "height_m", o["height_m"])
            _below("foot_width_m", o["foot_width_m"], "span_m / 2", 0.5 * o["span_m"])
            _below("end_height_m", o["end_height_m"], "height_m", o["height_m"], closed=True)
            hs = o["spring_height_m"]
            if hs > 0:
                _below("spring_height_m", hs, "height_m - crown_thickness_m", o["height_m"] - o["crown_thickness_m"])
                y_face = extrados_height(o["span_m"], o["height_m"], o["end_height_m"], o["foot_width_m"])
                _below("spring_height_m", hs, "extrados height above the feet's inner faces", y_face)
        self.specimen = self.outline()  # validate the outline now, before anything is written

    def grain_sizes(self):
        """(d1, d2) of the arch: 'thesis' 1.5 m / 0.465 m (Sec. 5.2.1), 'coarse' 3 m / fan,
        'fine' 0.75 / 0.2325 m, or a grain edge d1 in m (fan zones)."""
        r = self.resolution
        if r is None:
            r = "thesis"
        if r in ARCH_RESOLUTIONS:
            return ARCH_RESOLUTIONS[r]
        return grain_edge_from(r), None

    # ------------------------------------------------------------ set-up
    def outline(self) -> Specimen:
        o = self.opts
        if o["outline_csv"]:
            return arch_specimen(read_outline_csv(o["outline_csv"]), "outline_csv")
        d1, d2 = self.grain_sizes()
        seg = 0.5 * (d2 or d1)
        pts = parametric_outline(o["span_m"], o["height_m"], o["crown_thickness_m"], o["foot_width_m"],
                                 o["end_height_m"], seg, o["spring_height_m"])
        # the intrados stays below the extrados for any valid options: it is the steeper parabola, and
        # with a springing the check against the extrados at the inner faces covers the rest (the gap
        # between the two curves is smallest at the crown or at the faces)
        return arch_specimen(pts, "span_m/height_m/crown_thickness_m/foot_width_m/end_height_m/spring_height_m")

    def build(self):
        d1, d2 = self.grain_sizes()
        spec = self.specimen
        if d2 is not None and d2 > d1:
            raise ParameterError(f"zone edge {d2:g} m > grain edge {d1:g} m")
        tess = geometry.tessellate(spec, d1, self.seed)
        asm = geometry.assemble(spec, self.rock, tess, self.seed, d2)
        support = asm.nodes_tagged("support")
        if len(support) == 0:
            raise ParameterError("the arch has no node on its supports; use a finer resolution")
        loading = Loading(gravity_m_s2=(0.0, 0.0), fixed={int(i): 3 for i in support})
        return asm, loading, support

    def monitoring_nodes(self, asm) -> dict:
        """Boundary nodes nearest the top of the outline at x = centre (crown) and centre -+
        span / 4 (quarter spans)."""
        poly = self.specimen.polygon
        x0, y0, x1, y1 = poly.bounds
        xc, q = 0.5 * (x0 + x1), 0.25 * (x1 - x0)
        bnd = np.unique(asm.seg_nodes)
        xy = asm.node_ref[bnd]
        out = {}
        for name, xt in (("crown", xc), ("quarter_left", xc - q), ("quarter_right", xc + q)):
            cut = poly.intersection(LineString([(xt, y0 - 1.0), (xt, y1 + 1.0)]))
            top = cut.bounds[3] if not cut.is_empty else y1
            out[name] = int(bnd[np.argmin(np.hypot(xy[:, 0] - xt, xy[:, 1] - top))])
        return out

    def equilibrate(self, model, solver, prog):
        """Ramp gravity to g in ``gravity_increments``; equilibrium after each."""
        o = self.opts
        n, steps = o["gravity_increments"], 0
        for k in range(1, n + 1):
            model.gravity[None] = [0.0, -o["gravity_m_s2"] * k / n]
            steps += solver.relax(o["equilibrium_ratio"], o["gravity_steps"], chunk=200)
            solver.check_health()
            fc = model.failed_counts()
            prog.update(f"{self.name}: gravity {k}/{n}, {steps} steps, unbalanced "
                        f"{solver.unbalanced_force_ratio():.2e}, failed {fc['tension'] + fc['shear']}/{model.C}")
        return steps

    def srm_cap(self, gravity_steps) -> int:
        """Step cap of one SRM trial: ``srm_steps``, or with 0 ``srm_relaxation_times`` x the
        gravity equilibrium's step count, at least 100,000. A trial near the factor of safety
        relaxes about as slowly as the first loading did (it is the same structure, softer), and
        that time grows with the number of grains across the arch; a fixed cap fails slow
        but stable trials on fine meshes (measured in docs/arch.md)."""
        o = self.opts
        if o["srm_steps"] > 0:
            return int(o["srm_steps"])
        return max(100000, int(math.ceil(o["srm_relaxation_times"] * gravity_steps)))

    def srm_cap_rule(self, gravity_steps) -> str:
        o = self.opts
        if o["srm_steps"] > 0:
            return "srm_steps"
        return (f"srm_relaxation_times = {o['srm_relaxation_times']:g} x the {gravity_steps} steps of the gravity "
                "equilibrium, at least 100,000")

    def gravity_summary(self, model, solver, support, steps, mon) -> dict:
        u = model.displacements()
        weight = float(np.sum(model.mass_real_np)) * self.opts["gravity_m_s2"]  # N/m
        R = support_reaction(model, support)
        fc = model.failed_counts()
        return {"weight_n_per_m": weight, "support_reaction_n_per_m": [float(R[0]), float(R[1])],
                "reaction_weight_error": float((R[1] - weight) / weight),
                "gravity_steps": steps, "gravity_unbalanced_ratio": solver.unbalanced_force_ratio(),
                "gravity_failed_contacts": fc, "dead_weight_max_displacement_m": float(np.linalg.norm(u, axis=1).max()),
                "dead_weight_monitor_displacement_m": {k: float(np.linalg.norm(u[i])) for k, i in mon.items()}}

    # ------------------------------------------------------------ run
    def run(self, out=None, progress=True):
        self.init_runtime()
        self._t_start = time.time()
        out = None if out is None else pathlib.Path(out)
        if self.opts["mode"] == "srm":
            return self.run_srm(out, progress)
        return self.run_lifetime(out, progress)

    def _common(self, asm, support, mon):
        o = self.opts
        x0, y0, x1, y1 = self.specimen.polygon.bounds
        return {"scenario": self.name, "mode": o["mode"], "rock": self.rock.name, "seed": self.seed,
                "resolution": self.resolution, "grain_edge_m": self.grain_sizes()[0],
                "zone_edge_m": self.grain_sizes()[1], **asm.summary(), "options": o,
                "outline": "csv" if o["outline_csv"] else "parametric", "span_m": x1 - x0, "height_m": y1 - y0,
                "area_m2": self.specimen.area, "n_support_nodes": int(len(support)),
                "monitoring_nodes": {k: {"node": i, "xy_m": asm.node_ref[i].tolist()} for k, i in mon.items()}}

    def run_srm(self, out, progress):
        o = self.opts
        prog = Progress(progress)
        asm, loading, support = self.build()
        model = Model(asm, loading, self.settings)
        solver = Solver(model)
        self.model, self.solver, self.assembly = model, solver, asm
        mon = self.monitoring_nodes(asm)
        mon_ids = np.array(list(mon.values()))
        g_steps = self.equilibrate(model, solver, prog)
        grav = self.gravity_summary(model, solver, support, g_steps, mon)
        objects = {"model": model, "solver": solver}
        eq = checkpoint.snapshot(objects)
        base = base_strengths(model)
        x_eq = model.positions()
        state_eq = model.contact_states()
        u0 = np.linalg.norm(model.displacements()[mon_ids], axis=1).max()
        runaway = float(o["srm_runaway_ratio"] * max(u0, 1e-12))
        cap = self.srm_cap(g_steps)
        self.start_captures(keep=16)
        if out is not None:
            self.capture(model, 1.0, "F = 1 (equilibrium)")
        trials, rows, caps = [], {k: [] for k in self.trial_columns}, {}

        def trial(F):
            checkpoint.restore(objects, eq)
            reduce_strengths(model, base, F)
            done, converged, dmon = 0, False, 0.0
            while done < cap:
                k = min(1000, cap - done)
                used = solver.relax(o["srm_equilibrium_ratio"], k)
                done += used
                solver.check_health()
                dmon = float(np.linalg.norm(model.positions()[mon_ids] - x_eq[mon_ids], axis=1).max())
                if used < k:
                    converged = True
                    break
                if dmon > runaway:
                    break
                prog.update(f"{self.name} SRM F = {F:.4g}: {done} steps, unbalanced "
                            f"{solver.unbalanced_force_ratio():.2e}, monitor +{dmon:.3g} m")
            failed = bool(not converged or dmon > runaway)
            st = model.contact_states()
            new = (st != 0) & (state_eq == 0)
            u = model.displacements()
            rec = {"trial": len(trials) + 1, "trial_factor": F, "failed": int(failed), "converged": int(converged),
                   "steps": done, "unbalanced_ratio": solver.unbalanced_force_ratio(),
                   "max_displacement_m": float(np.linalg.norm(u, axis=1).max()),
                   "crown_displacement_m": float(np.linalg.norm(u[mon["crown"]])), "monitor_increment_m": dmon,
                   "new_failed_tension": int(np.sum(new & (st == 1))), "new_failed_shear": int(np.sum(new & (st == 2)))}
            trials.append({**rec, "failed": failed, "converged": converged,
                           "failed_location": self.failure_location(asm, new)})
            for k in self.trial_columns:
                rows[k].append(rec[k])
            if out is not None:
                caps[F] = (failed, self._capture_state(model))
            prog.update(f"{self.name} SRM F = {F:.4g}: {'failed' if failed else 'stable'} ({done} steps)")
            return failed

        res = strength_reduction(trial, o["srm_tolerance"], o["srm_f_start"], o["srm_f_max"])
        prog.done()
        first_failed = next((t for t in trials if t["failed"]), None)
        hi = res["fos_bracket"][1]
        critical = next((t for t in trials if t["trial_factor"] == hi), None)
        summary = {**self._common(asm, support, mon), **grav,
                   "factor_of_safety": res["factor_of_safety"], "fos_bracket": res["fos_bracket"],
                   "fos_censored": res["fos_censored"], "srm_tolerance": o["srm_tolerance"],
                   "failure_criterion": (f"trial failed: no equilibrium (unbalanced force ratio <= "
                                         f"{o['srm_equilibrium_ratio']:g}, no contact failing in the last 100 steps) "
                                         f"within {cap} steps ({self.srm_cap_rule(g_steps)}), or a monitoring "
                                         f"point moving more "
                                         f"than srm_runaway_ratio = {o['srm_runaway_ratio']:g} x its dead-weight "
                                         f"displacement ({runaway:.4g} m) beyond the equilibrated state"),
                   "srm_trial_steps": cap,
                   "reduced": "J_T, J_C, tan(phi) and residual J_T, J_C, tan(phi) of every sub-contact divided by F",
                   "trials": trials,
                   "failure_location": first_failed["failed_location"] if first_failed else None,
                   "failure_location_trial_factor": first_failed["trial_factor"] if first_failed else None,
                   "critical_failure_location": critical["failed_location"] if critical else None,
                   "steps": int(sum(r for r in rows["steps"])) + g_steps,
                   "wall_time_s": time.time() - self._t_start}
        self.trials = trials
        if out is not None:
            self.add_trial_captures(caps, hi)
            self.write_series(out, asm)
            self.write(out, summary, rows)
        return summary

    @staticmethod
    def _capture_state(model):
        from taichi_rock import vtu
        return vtu.capture(model)

    @staticmethod
    def failure_location(asm, mask) -> dict | None:
        """Length-weighted centroid (m) and extent of the sub-contacts in ``mask``."""
        if not np.any(mask):
            return None
        L = asm.sc_length[mask]
        p = 0.5 * (asm.node_ref[asm.sc_a[mask]] + asm.node_ref[asm.sc_b[mask]])
        c = (p * L[:, None]).sum(axis=0) / L.sum()
        return {"centroid_m": [float(c[0]), float(c[1])], "n_contacts": int(mask.sum()),
                "failed_length_m": float(L.sum()), "x_range_m": [float(p[:, 0].min()), float(p[:, 0].max())],
                "y_range_m": [float(p[:, 1].min()), float(p[:, 1].max())]}

    def law(self, asm):
        """The Charles set with C = 2 a0_mean / mean(L_i) (module docstring)."""
        import dataclasses
        o = self.opts
        law = law_from_preset(self.rock, o["law"], o["law_overrides"])
        if law.law != "charles":
            raise ParameterError(f"option law = {o['law']!r} is a {law.law} set; the arch lifetime uses a Charles "
                                 f"set (a0_mean_m): one of {sorted(k for k, v in self.rock.subcritical.items() if v.get('law') == 'charles')}")
        L_mean = float(np.mean(asm.sc_length))
        if not o["a0_mean_m"] < 0.5 * L_mean:  # a_i0 ~ U(0, C L_i) needs C < 1
            raise ParameterError(f"option a0_mean_m = {o['a0_mean_m']:g} m is outside its valid range (0, "
                                 f"{0.5 * L_mean:.4g}) m: below half the mean sub-contact length, {L_mean:.4g} m at "
                                 f"resolution {self.resolution!r}")
        C = 2.0 * o["a0_mean_m"] / L_mean
        return dataclasses.replace(law, initial_crack_ratio_C=C, initial_crack_length_m=None), C, L_mean

    def run_lifetime(self, out, progress):
        o = self.opts
        ckpt = None if out is None else out / "checkpoint.npz"
        if o["resume"] and (ckpt is None or not ckpt.exists()):
            raise ParameterError(f"resume: no checkpoint in {out} (option resume needs a folder with checkpoint.npz)")
        prog = Progress(progress)
        asm, loading, support = self.build()
        law, C, L_mean = self.law(asm)
        model = Model(asm, loading, self.settings)
        solver = Solver(model)
        creep = Creep(model, law, seed=self.seed, tolerance=o["tolerance"])
        self.model, self.solver, self.creep, self.assembly = model, solver, creep, asm
        objects = {"model": model, "solver": solver, "creep": creep}
        mon = self.monitoring_nodes(asm)
        names = ("crown", "quarter_left", "quarter_right")
        mon_ids = np.array([mon[k] for k in names])
        self.start_captures()

        def u_mon():
            return np.linalg.norm(model.positions()[mon_ids] - asm.node_ref[mon_ids], axis=1)

        if o["resume"]:
            st = checkpoint.load(ckpt, objects)
            rows, loop, creep.time, um0, grav = st["rows"], st["loop"], st["time"], st["um0"], st["gravity"]
            resumed_at = creep.time
        else:
            g_steps = self.equilibrate(model, solver, prog)
            grav = self.gravity_summary(model, solver, support, g_steps, mon)
            rows = {k: [] for k in self.curve_columns}
            loop, um0, resumed_at = None, float(u_mon().max()), None
        state = {"last": max(rows["crown_displacement_m"][-1], rows["quarter_left_displacement_m"][-1],
                             rows["quarter_right_displacement_m"][-1]) if rows["step"] else um0}
        um0 = max(um0, 1e-15)

        def record(n):
            u = u_mon()
            fc = model.failed_counts()
            vals = (creep.time, n, solver.steps, *u, fc["tension"], fc["shear"])
            for k, v in zip(self.curve_columns, vals):
                rows[k].append(int(v) if k in ("creep_step", "step", "failed_tension", "failed_shear") else float(v))

        def collapsed(s, cr):
            settled, um = relax_or_run_away(s, o, lambda: float(u_mon().max()), float(u_mon().max()),
                                            o["collapse_displacement_ratio"] * um0)
            jump = um - state["last"]
            state["last"] = um
            return bool((not settled and jump > o["collapse_ratio"] * um0) or um > o["collapse_displacement_ratio"] * um0)

        ckpts = CreepCheckpoints(o, out, objects, rows, creep, self.name,
                                 lambda: {"um0": um0, "gravity": grav, "seed": self.seed})

        def on_step(s, cr, loop_state):
            before = rows["failed_tension"][-1] + rows["failed_shear"][-1] if rows["step"] else 0
            record(loop_state["n"])
            nf = rows["failed_tension"][-1] + rows["failed_shear"][-1]
            if out is not None and nf > before:
                self.capture(model, cr.time, f"t = {cr.time:.3g} s")
            ckpts.after_step(loop_state)
            prog.update(f"{self.name} a0 = {o['a0_mean_m'] * 1e3:g} mm: t = {cr.time:.3e} s  crown "
                        f"{rows['crown_displacement_m'][-1]:.4e} m  failed {nf}/{model.C}",
                        min(1.0, math.log10(1 + cr.time) / math.log10(1 + o["t_max_s"])))

        failed_on_loading = False
        if loop is None:
            record(0)
            if out is not None:
                self.capture(model, 0.0, "dead weight")
            loop = {"n": 0, "dt_th": o["dt_min_s"], "mech0": solver.steps}
            failed_on_loading = grav["gravity_unbalanced_ratio"] > o["equilibrium_ratio"] and collapsed(solver, creep)
            state["last"] = um0
        if failed_on_loading:
            res = {"lifetime_s": 0.0, "censored": False, "creep_steps": 0, "mechanical_steps": 0}
        else:
            with ckpts.sigint:
                res = creep_to_failure(solver, creep, collapsed, o, on_step, loop)
        record(res["creep_steps"])
        prog.done()
        nf = np.array(rows["failed_tension"]) + np.array(rows["failed_shear"])
        rows["damage_index"] = list(damage_index(nf))
        st_c = model.contact_states()
        summary = {**self._common(asm, support, mon), **grav, **res, "failed_on_loading": failed_on_loading,
                   "a0_mean_m": o["a0_mean_m"], "initial_crack_ratio_C": C, "mean_subcontact_length_m": L_mean,
                   "a0_mean_realised_m": float(creep.a0.to_numpy()[: model.C].mean()),
                   "collapse_criterion": "relaxation unsettled after relax_steps + collapse_steps and u_m jump in "
                                         "that creep step > collapse_ratio x u_m(creep start), or u_m > "
                                         "collapse_displacement_ratio x u_m(creep start); u_m = largest monitoring "
                                         "point displacement since the start of loading",
                   "monitor_displacement_start_m": um0,
                   "monitor_displacement_end_m": float(u_mon().max()),
                   "law": law.law, "law_set": o["law"],
                   "law_parameters": {k: getattr(law, k) for k in law.__dataclass_fields__},
                   "scheme": o["scheme"], "stages": creep_stages(rows["time_s"], rows["crown_displacement_m"]),
                   "failed_contacts": model.failed_counts(),
                   "failure_location": self.failure_location(asm, st_c != 0),
                   "resumed_at_s": resumed_at, "steps": solver.steps, "wall_time_s": time.time() - self._t_start}
        self.curves = rows
        if out is not None:
            self.capture(model, float(np.nextafter(creep.time, np.inf)), "final")
            self.write_series(out, asm)
            self.write(out, summary, rows)
            ckpts.done()
        return summary
