"""Tunnel: time-dependent damage around a circular opening in Kirchberg II granite held
under constant boundary stresses (thesis Section 5.3, Figs. 5.5, 5.6).

Specimen (Sec. 5.3.1): a square plate ``width_m`` W0 = 50 mm with a central circular opening
``hole_diameter_m`` D0 = 12.5 mm, rock preset ``kirchberg``. The grains are graded: edge
``wall_grain_ratio`` x d1 at the opening wall, growing by ``grading`` m per m of distance from
the wall up to the resolution's d1 (``coarse``: d1 = 4 mm, 0.5 mm at the wall). With
``graded_stiffness`` (default) the contact stiffnesses kn, ks are multiplied by the local
grain-boundary density over that of a uniform tessellation of edge d1
(``geometry.graded_stiffness_scale``): with one kn (Pa/m) the fine ring would be softer than the
rock (each grain boundary adds a compliance 1 / kn, and there are about 1 / h of them per metre)
and shed hoop stress, reading 0.89 x Kirsch at the thesis resolution's 0.135 mm wall grains
(session 27; 1.07 with the scaling, the finite plate's concentration). ``stiffness_grading``
says how the density is known: ``joint-density`` (default since session 37) measures it on the
tessellation; ``size-function`` (sessions 27-36) took d1 / h(x) from the grading asked for, which
the Lloyd relaxation does not deliver (the wall cells come out larger), so the wall ring was
stiffer than the rock: 1.12 x the finite plate's wall stress in Coconino sandstone at ``coarse``,
whose contacts are only 2.1 x stiffer than its grains there (kn x 4 mm against E), against
1.01-1.04 with uniform grains (docs/tunnel_elastic_coconino*.md). Loading:
pressure s0 = ``s0_pa`` on top and bottom, k0 s0 on left and right (compression positive in
the option; the model is tension positive), held constant; the bottom-centre node is held in
x and y and the top-centre node in x (no rigid-body modes, no load carried: the pressures
balance). ``boundary = kirsch`` loads the four sides instead by the tractions of Kirsch's
infinite-plate field for s0, k0 s0 (``taichi_rock.analysis.kirsch``, normal and shear,
segment by segment: ``taichi_rock.loading.segment_loads``): the plate is then a cut-out of
an infinite plate, Kirsch's field is its exact elastic answer, and the elastic check's finite
plate reference is Kirsch's field itself (docs/tunnel_elastic_kirsch.md).

Stages:

1. **Elastic check** (before any damage) on an *elastic copy* of the model: the same
   tessellation and minerals, every contact with ``Rock.with_contact`` strengths of 1e12 Pa
   (unbreakable; stiffnesses unchanged), loaded to s0 and relaxed. The tangential stress in the
   first ring of zones at the wall (centroids within ``kirsch_band_m``, default 2 wall grain
   edges, of the wall, +-12 deg around the sidewalls at 0/180 deg and around crown and invert
   at 90/270 deg) is compared with the Kirsch field of an infinite plate (tests/test_kirsch.py's
   method): the model's wall stress is Kirsch's wall value plus the mean of (model - Kirsch) at
   the same centroids (an additive gradient correction: the crown value for k0 = 0.25,
   -0.25 s0, is small, so a ratio of band means is ill-conditioned there). Ratios
   simulated / Kirsch: ``kirsch_sidewall_ratio`` (Kirsch (3 - k0) s0 compression),
   ``kirsch_crown_ratio`` ((3 k0 - 1) s0 compression; None for |3 k0 - 1| < 0.02).
   W0 / D0 = 4 is not an infinite plate: the square plate concentrates more stress than
   Kirsch, and the Kirsch ratios include that. The same band is therefore also compared with
   the finite plate's own continuum field (``taichi_rock.analysis.plate_hole``, finite
   elements; wall / Kirsch 1.195 / 1.476 at k0 = 0, 1.169 / 2.32 at 0.25, 1.101 / 0.970 at
   0.75, 1.054 at 1, sidewall / crown): ``plate_sidewall_ratio``, ``plate_crown_ratio``
   (simulated / finite plate: the model's own error) and ``plate_kirsch_*_ratio`` (finite
   plate / Kirsch: the plate's share). Mode ``elastic`` runs this stage alone.
2. **Ramp** of the real (breakable) model: the boundary pressures rise to s0, k0 s0 in
   ``load_increments`` equal steps, mechanical equilibrium (or ``relax_steps``) after each.
   Contacts may already fail here (e.g. the crown tension for k0 = 0 exceeds J_T).
3. **Creep** (``taichi_rock.creep``, Hillig-Charles set ``law``, default HC-1, Table 4.6)
   alternating with relaxation under the held pressures until collapse or ``t_max_s``.

Collapse criterion (as ``scenarios.creep`` with the strain replaced by the wall
displacement): the wall displacement ``u_w`` is the RMS over the opening-wall nodes of their
displacement relative to the wall's mean (rigid) displacement since the start of loading.
After a creep step, if the relaxation does not settle within ``relax_steps`` (unbalanced
force ratio above ``creep_equilibrium_ratio``) it is continued up to ``collapse_steps``; the
tunnel has collapsed if it still has not settled and u_w grew in that creep step by more than
``collapse_ratio`` x u_w at the start of creep (relaxation not converging + a jump of the
wall displacement), or, at any time, if u_w exceeds ``collapse_wall_fraction`` x the radius
(a displacement run-away of the wall). The same test right after the ramp gives lifetime 0
(``failed_on_loading``). Reaching ``t_max_s`` or ``max_creep_steps`` first gives a censored
lifetime (a lower bound).

Summary: k0, s0, lifetime (censored), Kirsch ratios and wall stresses, failed contacts, the
crack-orientation statistics (``taichi_rock.analysis.failure_modes.orientation_histogram``
about the vertical axis: failed length within 30 deg of vertical, tension / shear split) and
the angular position of the failed contacts around the opening (0 deg: sidewall, 90 deg:
crown/invert, folded into [0, 90]), the law and its parameters, creep stages of u_w(t).
Curves: time, u_w, horizontal and vertical diameter change, failed counts, damage index.
VTU snapshots (loaded, each creep step with new failures thinned to 12, final) for
``taichi-rock render DIR``. Checkpoint / resume as ``scenarios.creep`` (RunInterrupted).
"""
import math
import pathlib
import time

import numpy as np

from taichi_rock import checkpoint, geometry, vtu
from taichi_rock.analysis.creep_stages import creep_stages, damage_index
from taichi_rock.analysis.failure_modes import orientation_histogram
from taichi_rock.analysis.kirsch import kirsch_polar, kirsch_stress
from taichi_rock.analysis.plate_hole import unit_plate
from taichi_rock.creep import Creep, law_from_preset
from taichi_rock.loading import Loading, segment_loads
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver
from taichi_rock.srm import base_strengths, reduce_strengths, strength_reduction

from .base import Option, Progress, Scenario
from .creep import CreepCheckpoints, creep_to_failure, relax_or_run_away

UNBREAKABLE_PA = 1e12
BOUNDARIES = ("uniform", "kirsch")
OUTER = ("top", "bottom", "left", "right")


# ------------------------------------------------------------------ Kirsch (shared with the tests)
def kirsch_tangential(xy, centre, radius, s0, k0):
    """Kirsch tangential stress (Pa, tension positive) at points ``xy`` of an infinite plate
    with a hole of ``radius`` at ``centre`` under vertical compression s0, horizontal k0 s0.
    Returns (sigma_tt, r, theta)."""
    _, s_tt, _, r, th = kirsch_polar(np.asarray(xy, float) - np.asarray(centre, float), radius, s0, k0)
    return s_tt, r, th


def kirsch_wall(s0, k0, where):
    """Kirsch wall tangential stress, tension positive: sidewall -(3 - k0) s0, crown -(3 k0 - 1) s0."""
    return -(3.0 - k0) * s0 if where == "sidewall" else -(3.0 * k0 - 1.0) * s0


def kirsch_reference(radius, s0, k0):
    """Kirsch's infinite plate as a wall-stress reference for ``wall_stress``: (tangential stress
    at points relative to the centre, wall value at 'sidewall' / 'crown'), Pa, tension positive."""
    return (lambda rel: kirsch_tangential(rel, (0.0, 0.0), radius, s0, k0)[0],
            lambda where: kirsch_wall(s0, k0, where))


def finite_plate_reference(width, diameter, s0, k0):
    """The finite square plate's elastic field (``taichi_rock.analysis.plate_hole``, finite
    elements) as the same kind of reference: what a correct continuum gives for this plate."""
    plate = unit_plate(round(width / diameter, 9), k0)
    return (lambda rel: s0 * plate.tangential(np.asarray(rel, float) / diameter),
            lambda where: s0 * plate.wall(where))


def wall_band(asm, sig, centre, radius, band):
    """Zones whose centroids lie within ``band`` of the opening wall: (centroids relative to the
    centre, r, position angle theta, tangential stress of the model), Pa, tension positive."""
    rel = asm.node_ref[asm.zone_nodes].mean(axis=1) - np.asarray(centre, float)
    r, th = np.hypot(rel[:, 0], rel[:, 1]), np.arctan2(rel[:, 1], rel[:, 0])
    et = np.column_stack([-np.sin(th), np.cos(th)])
    s_tt = np.einsum("ni,nij,nj->n", et, sig, et)
    near = r < radius + band
    return rel[near], r[near], th[near], s_tt[near]


def wall_stress(wall_zones, where, reference, half_angle=12.0):
    """Model tangential wall stress at the sidewalls (0/180 deg) or crown + invert (90/270 deg).

    ``wall_zones``: ``wall_band``'s zones; those within +-``half_angle`` of the position are
    used, wall value = the reference's wall value + mean(model - reference) over them
    (``reference``: a pair from ``kirsch_reference`` or ``finite_plate_reference``). Returns
    (Pa, n_zones)."""
    tangential, wall = reference
    rel, _, th, s_tt = wall_zones
    theta = 0.0 if where == "sidewall" else 90.0
    dth = (np.degrees(th) - theta + 90.0) % 180.0 - 90.0  # both sides of the opening
    sel = np.abs(dth) < half_angle
    if not sel.any():
        return float("nan"), 0
    return float(wall(where) + np.mean(s_tt[sel] - tangential(rel[sel]))), int(sel.sum())


class Tunnel(Scenario):
    name = "tunnel"
    description = "circular opening in a plate under constant s0, k0 s0: Kirsch check, damage, lifetime (Sec. 5.3)"
    modes = ("lifetime", "strength", "srm", "elastic")  # the CLI's --lifetime / --srm set option mode
    options = {
        "width_m": Option(0.05, "plate width and height W0 (Sec. 5.3.1: 50 mm)", 0, None, lo_open=True, unit="m"),
        "hole_diameter_m": Option(0.0125, "opening diameter D0 (Sec. 5.3.1: 12.5 mm), < width_m", 0, None,
                                  lo_open=True, unit="m"),
        "s0_pa": Option(60e6, "vertical boundary stress s0, compression (Sec. 5.3.1: 60 MPa)", 0, None,
                        lo_open=True, unit="Pa"),
        "k0": Option(0.0, "horizontal / vertical boundary stress (thesis: 0, 0.25, 0.75, 1)", 0, 1),
        "law": Option("HC-1", "subcritical parameter set of the rock preset (Sec. 5.3.1: HC-1)"),
        "law_overrides": Option("", "comma list param=value replacing parameters of the law set"),
        "t_max_s": Option(1e60, "time limit; a run reaching it is censored (a lower bound). Far beyond "
                           "engineering times on purpose: at low stress the laws give finite, geologic "
                           "lifetimes, and their order is what a comparison needs", 0, None, lo_open=True,
                           unit="s"),
        "scheme": Option("error-controlled", "time-step scheme: error-controlled or thesis (Eq. 4.17)"),
        "dt_min_s": Option(1e-5, "Eq. 4.17: minimum time step", 0, None, lo_open=True, unit="s"),
        "dt_max_s": Option(1e3, "Eq. 4.17: maximum time step", 0, None, lo_open=True, unit="s"),
        "wall_grain_ratio": Option(0.125, "grain edge at the opening wall / d1 of the resolution", 0, 1,
                                   lo_open=True),
        "grading": Option(0.15, "growth of the grain edge per distance from the wall (m/m)", 0, None),
        "graded_stiffness": Option(True, "contact kn, ks x the local grain-boundary density over d1's in the "
                                   "graded ring (see stiffness_grading), so that the modulus does not fall with "
                                   "the grain size (False: one kn, ks; the tunnel pages before session 27)"),
        "stiffness_grading": Option("joint-density", "graded_stiffness: the local grain-boundary density "
                                    "measured on the tessellation ('joint-density') or taken from the grading "
                                    "asked for ('size-function', sessions 27-36)",
                                    choices=geometry.grading.MEASURES),
        "boundary": Option("uniform", "outer boundary loads: 'uniform' pressures s0 and k0 s0 (the thesis), or "
                           "'kirsch': the tractions of Kirsch's infinite-plate field at each boundary segment "
                           "(the plate cut out of an infinite plate under s0, k0 s0: Kirsch is then its exact "
                           "elastic answer)", choices=BOUNDARIES),
        "kirsch_band_m": Option(0.0, "elastic check: zone centroids within this of the wall (0: 2 wall grains)",
                                0, None, unit="m"),
        "load_increments": Option(10, "ramp: pressure increments, equilibrium after each", 1, None),
        "creep_equilibrium_ratio": Option(1e-4, "relaxation: unbalanced force ratio", 0, 1, lo_open=True),
        "relax_steps": Option(20000, "relaxation: step cap (ramp increment, after a creep step)", 1, None),
        "elastic_relax_steps": Option(80000, "elastic check: step cap", 1, None),
        "collapse_steps": Option(40000, "further relaxation that decides whether the wall runs away", 0, None),
        "collapse_ratio": Option(0.2, "collapse: jump of u_w in one creep step / u_w at the start of creep", 0,
                                 None, lo_open=True),
        "collapse_wall_fraction": Option(0.05, "collapse: u_w / opening radius", 0, None, lo_open=True),
        "max_creep_steps": Option(5000, "cap on creep steps (then censored)", 1, None),
        "checkpoint_every_s": Option(60.0, "wall seconds between checkpoints (0: none)", 0, None, unit="s"),
        "resume": Option(False, "continue from OUT/checkpoint.npz"),
        "stop_after_creep_steps": Option(0, "checkpoint and stop after this many creep steps (0: run on)", 0, None),
        "mode": Option("lifetime", "lifetime: hold s0 and creep to collapse; strength: the time-independent "
                       "test, raise s0 (k0 fixed) until the opening collapses; srm: the time-independent "
                       "test at the held s0, strength reduction (J_T, J_C, tan(phi) / F) to a factor of safety; "
                       "elastic: the elastic check alone (wall stresses against Kirsch and the finite plate)",
                       choices=("lifetime", "strength", "srm", "elastic")),
        "srm_f_start": Option(2.0, "srm mode: first trial factor, doubled while stable", 1, None, lo_open=True),
        "srm_f_max": Option(64.0, "srm mode: largest trial factor (beyond: censored)", 1, None, lo_open=True),
        "srm_tolerance": Option(0.05, "srm mode: final width of the bracket [stable F, failed F]", 0, None,
                                lo_open=True),
        "strength_increment": Option(0.025, "strength mode: s0 increment as a fraction of s0_pa", 0, 1,
                                     lo_open=True),
        "max_load_factor": Option(5.0, "strength mode: stop (censored) at this multiple of s0_pa", 0, None,
                                  lo_open=True),
    }
    curve_columns = ("time_s", "creep_step", "step", "wall_displacement_m", "dx_hole_m", "dy_hole_m",
                     "failed_tension", "failed_shear")

    def __init__(self, rock="kirchberg", **kw):
        super().__init__(rock=rock, **kw)
        o = self.opts
        if not o["hole_diameter_m"] < o["width_m"]:
            raise ParameterError(f"option hole_diameter_m = {o['hole_diameter_m']:g} m must lie in (0, width_m = "
                                 f"{o['width_m']:g}) m: the opening must fit inside the plate")
        if o["scheme"] not in ("error-controlled", "thesis"):
            raise ParameterError(f"option scheme = {o['scheme']!r}; valid: error-controlled, thesis")
        if o["resume"] and o["mode"] != "lifetime":
            raise ParameterError(f"option resume: only mode lifetime checkpoints (mode {o['mode']} restarts; "
                                 "it takes about a minute at resolution coarse)")
        if not o["srm_f_start"] <= o["srm_f_max"]:
            raise ParameterError(f"option srm_f_start = {o['srm_f_start']:g} is outside its valid range (1, "
                                 f"srm_f_max = {o['srm_f_max']:g}]")

    # ------------------------------------------------------------ set-up
    def grading(self):
        """(h(x, y), d1, wall grain edge): the local grain edge of the graded tessellation, from the
        wall edge ``wall_grain_ratio`` x d1 growing by ``grading`` m/m up to the resolution's d1."""
        o = self.opts
        d1, _ = self.grain_sizes()
        W, D = o["width_m"], o["hole_diameter_m"]
        a, c, g = 0.5 * D, 0.5 * W, o["grading"]
        hmin = min(o["wall_grain_ratio"] * d1, 0.25 * (0.5 * (W - D)))
        size = lambda x, y: np.minimum(hmin + g * np.maximum(np.hypot(x - c, y - c) - a, 0.0), d1)  # noqa
        return size, d1, hmin

    def geometry(self):
        o = self.opts
        d1, d2 = self.grain_sizes()
        W, D = o["width_m"], o["hole_diameter_m"]
        a = 0.5 * D
        if d1 > 0.5 * (W - D):
            raise ParameterError(f"grain edge d1 = {d1:g} m of resolution {self.resolution!r} is larger than half "
                                 f"the ligament (W0 - D0)/2 = {0.5 * (W - D):g} m; use a finer resolution")
        size, _, hmin = self.grading()
        c = (0.5 * W, 0.5 * W)
        spec = geometry.plate_with_hole(W, W, D, segment_m=0.5 * hmin)
        tess = geometry.tessellate(spec, hmin, self.seed, size_function=size)
        return spec, tess, d2, hmin, np.array(c), a

    def assemble(self, rock, spec, tess, d2):
        """The assembly of ``geometry()``'s tessellation; with ``graded_stiffness`` the contact
        stiffnesses scaled by d1 / h (``geometry.graded_stiffness_scale``)."""
        asm = geometry.assemble(spec, rock, tess, self.seed, d2)
        if self.opts["graded_stiffness"]:
            size, d1, _ = self.grading()
            asm.sc_stiffness_scale = geometry.graded_stiffness_scale(asm, size, d1, self.opts["stiffness_grading"])
        return asm

    def set_boundary_stress(self, model, s0):
        """Boundary ``uniform``: pressure s0 on top and bottom, k0 s0 on left and right. Boundary
        ``kirsch``: on the same four sides the tractions of Kirsch's field for s0, k0 s0
        (``loading.segment_loads``; shear tractions included)."""
        o = self.opts
        k0 = o["k0"]
        if o["boundary"] == "kirsch":
            centre, radius = 0.5 * o["width_m"], 0.5 * o["hole_diameter_m"]
            model.set_segment_loads(*segment_loads(
                model.assembly, lambda x: kirsch_stress(x - centre, radius, s0, k0), OUTER))
            return
        for tag, p in zip(OUTER, (s0, s0, k0 * s0, k0 * s0)):
            model.set_pressure(tag, p)

    def loading(self, asm, c):
        """The supports (bottom-centre node in x and y, top-centre node in x) and the four loaded
        sides at zero load; ``set_boundary_stress`` then applies s0, k0 s0."""
        xy = asm.node_ref
        bot, top = asm.nodes_tagged("bottom"), asm.nodes_tagged("top")
        fixed = {int(bot[np.argmin(np.abs(xy[bot, 0] - c[0]))]): 3, int(top[np.argmin(np.abs(xy[top, 0] - c[0]))]): 1}
        return Loading(pressures={tag: 0.0 for tag in OUTER}, fixed=fixed)

    def elastic_check(self, spec, tess, d2, hmin, c, a, prog, keep_state=False):
        """Stage 1 on an unbreakable copy: Kirsch and finite-plate wall ratios (see the module
        docstring). With ``keep_state`` (mode elastic) the loaded state and the wall band's hoop
        stress profile are kept as ``elastic_state`` and ``elastic_profile``."""
        o = self.opts
        el = self.rock.with_contact(tensile_strength_pa=UNBREAKABLE_PA, cohesion_pa=UNBREAKABLE_PA)
        asm = self.assemble(el, spec, tess, d2)
        model = Model(asm, self.loading(asm, c), self.settings)
        self.set_boundary_stress(model, o["s0_pa"])
        solver = Solver(model)
        prog.update(f"{self.name} elastic check (unbreakable copy)")
        steps = solver.relax(1e-5, o["elastic_relax_steps"], chunk=500, watch_failures=False)
        sig = model.zone_stress()
        band = o["kirsch_band_m"] or 2.0 * hmin
        s0, k0 = o["s0_pa"], o["k0"]
        res = {"elastic_steps": steps, "elastic_unbalanced_ratio": solver.unbalanced_force_ratio(),
               "kirsch_band_m": band, "elastic_failed": model.C - model.failed_counts()["intact"]}
        kirsch = kirsch_reference(a, s0, k0)
        # with Kirsch's tractions on the boundary the plate's own continuum answer is Kirsch's field
        plate = kirsch if o["boundary"] == "kirsch" else finite_plate_reference(o["width_m"], o["hole_diameter_m"],
                                                                                 s0, k0)
        zones = wall_band(asm, sig, c, a, band)
        for where in ("sidewall", "crown"):
            sim, n = wall_stress(zones, where, kirsch)
            ref = kirsch_wall(s0, k0, where)
            ok = abs(ref) >= 0.02 * s0
            res[f"kirsch_{where}_pa"] = -ref  # compression positive, as the thesis quotes them
            res[f"simulated_{where}_pa"] = -sim
            res[f"kirsch_{where}_ratio"] = sim / ref if ok else None
            res[f"kirsch_{where}_zones"] = n
            # the same band against the finite plate's continuum field: the model's own error
            sim_p, _ = wall_stress(zones, where, plate)
            ref_p = plate[1](where)
            ok_p = abs(ref_p) >= 0.02 * s0
            res[f"plate_{where}_pa"] = -ref_p
            res[f"plate_{where}_ratio"] = sim_p / ref_p if ok_p else None
            res[f"plate_kirsch_{where}_ratio"] = ref_p / ref if ok else None
        if keep_state:
            rel, r, th, s_tt = zones
            order = np.argsort(th)
            self.elastic_state = (asm, vtu.capture(model))
            self.elastic_profile = {"position_deg": np.degrees(th[order]), "r_m": r[order],
                                    "tangential_model_pa": s_tt[order], "tangential_plate_pa": plate[0](rel[order]),
                                    "tangential_kirsch_pa": kirsch[0](rel[order])}
        return res

    def build_loaded_at_zero(self, prog):
        """The breakable model at zero load and the elastic check of its unbreakable copy.
        Returns (model, solver, assembly, u_wall, (wall grain edge, centre, radius), elastic)."""
        spec, tess, d2, hmin, c, a = self.geometry()
        asm = self.assemble(self.rock, spec, tess, d2)
        model = Model(asm, self.loading(asm, c), self.settings)
        solver = Solver(model)
        self.model, self.solver, self.assembly = model, solver, asm
        wall = asm.nodes_tagged("hole")

        def u_wall():
            return wall_rms(model.positions()[wall] - asm.node_ref[wall])

        return model, solver, asm, u_wall, (hmin, c, a), self.elastic_check(spec, tess, d2, hmin, c, a, prog)

    def ramp(self, model, solver, prog) -> dict:
        """Stage 2: boundary pressures up to s0, k0 s0 in ``load_increments`` steps, each relaxed."""
        o = self.opts
        n_inc, steps = o["load_increments"], 0
        for k in range(1, n_inc + 1):
            s = o["s0_pa"] * k / n_inc
            self.set_boundary_stress(model, s)
            steps += solver.relax(o["creep_equilibrium_ratio"], o["relax_steps"])
            fc = model.failed_counts()
            prog.update(f"{self.name} k0 = {o['k0']:g}: loading {s / 1e6:.1f} MPa, failed "
                        f"{fc['tension'] + fc['shear']}/{model.C}")
        return {"steps": steps, "unbalanced_ratio": solver.unbalanced_force_ratio(),
                "failed_contacts": model.failed_counts()}

    # ------------------------------------------------------------ statistics
    def failure_statistics(self, asm, state, c, a):
        h = orientation_histogram(asm, state, axis_angle_deg=90.0, within_deg=30.0)
        L = asm.sc_length
        failed = state != 0
        tot = float(L[failed].sum())
        out = {"failed_length_m": tot,
               "tension_length_fraction": float(L[state == 1].sum() / tot) if tot > 0 else None,
               "shear_length_fraction": float(L[state == 2].sum() / tot) if tot > 0 else None,
               "fraction_within_30deg_of_vertical": _num(h["failed"]["fraction_within"]),
               "tension_within_30deg_of_vertical": _num(h["tension"]["fraction_within"]),
               "shear_within_30deg_of_vertical": _num(h["shear"]["fraction_within"]),
               "all_contacts_within_30deg_of_vertical": _num(h["all"]["fraction_within"]),
               "vertical_enrichment": _num(h["axial_enrichment"]),
               "dominant_angle_from_vertical_deg": _num(h["failed"]["dominant_angle_deg"]),
               "anisotropy": _num(h["failed"]["anisotropy"]),
               "histogram_from_vertical": [_num(v) for v in h["failed"]["histogram"]],
               "histogram_bin_edges_deg": [float(v) for v in h["bin_edges_deg"]]}
        # where around the opening: position angle folded into [0, 90] (0 sidewall, 90 crown/invert)
        p = asm.node_ref[asm.sc_a] - c
        r = np.hypot(p[:, 0], p[:, 1])
        pos = np.degrees(np.arctan2(np.abs(p[:, 1]), np.abs(p[:, 0])))
        near = failed & (r <= 2.0 * a)  # within one radius of the wall
        wn = float(L[near].sum())
        out["near_wall_length_fraction"] = wn / tot if tot > 0 else None
        if wn > 0:
            out["near_wall_mean_position_deg"] = float(np.sum(L[near] * pos[near]) / wn)
            out["near_wall_sidewall_fraction"] = float(L[near & (pos < 30)].sum() / wn)
            out["near_wall_crown_fraction"] = float(L[near & (pos > 60)].sum() / wn)
            hist, _ = np.histogram(pos[near], bins=np.arange(0.0, 91.0, 15.0), weights=L[near])
            out["near_wall_position_histogram"] = [float(v) for v in hist / wn]
        return out

    # ------------------------------------------------------------ run
    def run(self, out=None, progress=True):
        self.init_runtime()
        if self.opts["mode"] == "strength":
            return self.run_strength(out, progress)
        if self.opts["mode"] == "srm":
            return self.run_srm(out, progress)
        if self.opts["mode"] == "elastic":
            return self.run_elastic(out, progress)
        t_start = time.time()
        o = self.opts
        out = None if out is None else pathlib.Path(out)
        law = law_from_preset(self.rock, o["law"], o["law_overrides"])
        ckpt = None if out is None else out / "checkpoint.npz"
        if o["resume"] and (ckpt is None or not ckpt.exists()):
            raise ParameterError(f"resume: no checkpoint in {out} (option resume needs a folder with checkpoint.npz)")
        prog = Progress(progress)
        spec, tess, d2, hmin, c, a = self.geometry()
        asm = self.assemble(self.rock, spec, tess, d2)
        model = Model(asm, self.loading(asm, c), self.settings)
        solver = Solver(model)
        creep = Creep(model, law, seed=self.seed)
        self.model, self.solver, self.creep, self.assembly = model, solver, creep, asm
        objects = {"model": model, "solver": solver, "creep": creep}
        wall = asm.nodes_tagged("hole")
        rel0 = asm.node_ref[wall] - c
        ix = (np.argmax(rel0[:, 0]), np.argmin(rel0[:, 0]))
        iy = (np.argmax(rel0[:, 1]), np.argmin(rel0[:, 1]))
        self.start_captures()

        def wall_state():
            u = model.positions()[wall] - asm.node_ref[wall]
            return wall_rms(u), float(u[ix[0], 0] - u[ix[1], 0]), float(u[iy[0], 1] - u[iy[1], 1])

        if o["resume"]:
            st = checkpoint.load(ckpt, objects, hint="graded_stiffness must be set as in the run; a tunnel run "
                                 "made before session 27 had one contact stiffness: --set graded_stiffness=false")
            rows, loop, creep.time, uw0 = st["rows"], st["loop"], st["time"], st["uw0"]
            elastic, ramp = st["elastic"], st["ramp"]
            resumed_at = creep.time
        else:
            elastic = self.elastic_check(spec, tess, d2, hmin, c, a, prog)
            ramp = self.ramp(model, solver, prog)
            rows = {k: [] for k in self.curve_columns}
            loop, uw0, resumed_at = None, wall_state()[0], None
        state = {"last": rows["wall_displacement_m"][-1] if rows["wall_displacement_m"] else uw0}

        def record(n):
            uw, dx, dy = wall_state()
            fc = model.failed_counts()
            vals = (creep.time, n, solver.steps, uw, dx, dy, fc["tension"], fc["shear"])
            for k, v in zip(self.curve_columns, vals):
                rows[k].append(int(v) if k in ("creep_step", "step", "failed_tension", "failed_shear") else float(v))

        def collapsed(s, cr):
            settled, uw = relax_or_run_away(s, o, lambda: wall_state()[0], wall_state()[0],
                                            o["collapse_wall_fraction"] * a)
            jump = uw - state["last"]
            state["last"] = uw
            return wall_collapsed(o, settled, jump, uw0, uw, o["collapse_wall_fraction"] * a)

        ckpts = CreepCheckpoints(o, out, objects, rows, creep, self.name,
                                 lambda: {"uw0": uw0, "elastic": elastic, "ramp": ramp, "seed": self.seed})

        def on_step(s, cr, loop_state):
            before = rows["failed_tension"][-1] + rows["failed_shear"][-1] if rows["step"] else 0
            record(loop_state["n"])
            nf = rows["failed_tension"][-1] + rows["failed_shear"][-1]
            if out is not None and nf > before:
                self.capture(model, cr.time, f"t = {cr.time:.3g} s")
            ckpts.after_step(loop_state)
            prog.update(f"{self.name} k0 = {o['k0']:g}: t = {cr.time:.3e} s  u_w {rows['wall_displacement_m'][-1]:.3e} m"
                        f"  failed {nf}/{model.C}", min(1.0, math.log10(1 + cr.time) / math.log10(1 + o["t_max_s"])))

        failed_on_loading = False
        if loop is None:
            record(0)
            if out is not None:
                self.capture(model, 0.0, "loaded")
            loop = {"n": 0, "dt_th": o["dt_min_s"], "mech0": solver.steps}
            failed_on_loading = ramp["unbalanced_ratio"] > o["creep_equilibrium_ratio"] and collapsed(solver, creep)
            state["last"] = uw0  # the ramp is not a creep-step jump
        if failed_on_loading:
            res = {"lifetime_s": 0.0, "censored": False, "creep_steps": 0, "mechanical_steps": 0}
        else:
            with ckpts.sigint:
                res = creep_to_failure(solver, creep, collapsed, o, on_step, loop)
        record(res["creep_steps"])
        prog.done()
        nf = np.array(rows["failed_tension"]) + np.array(rows["failed_shear"])
        rows["damage_index"] = list(damage_index(nf))
        state_c = model.contact_states()
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **asm.summary(), "options": o, "k0": o["k0"], "s0_pa": o["s0_pa"], "width_m": o["width_m"],
                   "hole_diameter_m": o["hole_diameter_m"], "wall_grain_edge_m": hmin, **res,
                   "failed_on_loading": failed_on_loading, **elastic, "ramp": ramp,
                   "collapse_criterion": "relaxation unsettled after relax_steps + collapse_steps and u_w jump in "
                                         "that creep step > collapse_ratio x u_w(creep start), or u_w > "
                                         "collapse_wall_fraction x radius",
                   "wall_displacement_start_m": uw0, "wall_displacement_end_m": rows["wall_displacement_m"][-1],
                   "law": law.law, "law_set": o["law"],
                   "law_parameters": {k: getattr(law, k) for k in law.__dataclass_fields__},
                   "scheme": o["scheme"], "stages": creep_stages(rows["time_s"], rows["wall_displacement_m"]),
                   "failed_contacts": model.failed_counts(), "n_contacts": model.C,
                   "orientation": self.failure_statistics(asm, state_c, c, a), "resumed_at_s": resumed_at,
                   "wall_time_s": time.time() - t_start}
        self.curves = rows
        if out is not None:
            self.capture(model, float(np.nextafter(creep.time, np.inf)), "final")
            self.write_series(out, asm)
            self.write(out, summary, rows)
            ckpts.done()
        return summary


    def run_strength(self, out=None, progress=True):
        """Time-independent test (the thesis's comparison patterns, after Zhu et al. 2005): the
        boundary stresses rise in steps of ``strength_increment`` x s0 (k0 fixed), each relaxed to
        equilibrium, until the opening collapses. Collapse: the relaxation does not settle within
        ``relax_steps`` + ``collapse_steps`` and the wall displacement u_w grew in that increment
        by more than ``collapse_ratio`` x u_w before it, or u_w exceeds its elastic part by more
        than ``collapse_wall_fraction`` x the radius (elastic part: k x u_w after the first
        increment, at the k-th; without it, the elastic u_w alone, ~13 um per 60 MPa at
        ``coarse``, passes 5 % of the radius near s0 = 1.5 GPa). The strength is the s0 of the
        collapsing increment, bracketed by the last stable one; reaching ``max_load_factor`` x s0
        first is censored."""
        t_start = time.time()
        o = self.opts
        out = None if out is None else pathlib.Path(out)
        prog = Progress(progress)
        model, solver, asm, u_wall, (hmin, c, a), elastic = self.build_loaded_at_zero(prog)
        self.start_captures()
        cols = ("s0_pa", "step", "wall_displacement_m", "failed_tension", "failed_shear", "unbalanced_ratio")
        rows = {k: [] for k in cols}
        ds, s_max = o["strength_increment"] * o["s0_pa"], o["max_load_factor"] * o["s0_pa"]
        limit = o["collapse_wall_fraction"] * a
        stable, failed_at, k, uw_first = 0.0, None, 0, 0.0
        while (k + 1) * ds <= s_max * (1 + 1e-12):
            k += 1
            s = k * ds
            uw_before = u_wall()
            self.set_boundary_stress(model, s)
            solver.relax(o["creep_equilibrium_ratio"], o["relax_steps"])
            uw_elastic = k * uw_first  # linear in the load; 0 in the first increment
            settled, uw = relax_or_run_away(solver, o, u_wall, u_wall(), limit + uw_elastic)
            uw_first = uw_first or uw
            fc = model.failed_counts()
            for key, v in zip(cols, (s, solver.steps, uw, fc["tension"], fc["shear"], solver.unbalanced_force_ratio())):
                rows[key].append(v)
            if out is not None:
                self.capture(model, s, f"s0 {s / 1e6:.1f} MPa")
            prog.update(f"{self.name} k0 = {o['k0']:g}: s0 {s / 1e6:.1f} MPa  u_w {uw:.3e} m  failed "
                        f"{fc['tension'] + fc['shear']}/{model.C}", s / s_max)
            if wall_collapsed(o, settled, uw - uw_before, max(uw_before, 1e-30), uw - uw_elastic, limit):
                failed_at = s
                break
            stable = s
        prog.done()
        rows["damage_index"] = list(damage_index(np.array(rows["failed_tension"]) + np.array(rows["failed_shear"])))
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **asm.summary(), "options": o, "mode": "strength", "k0": o["k0"], "s0_pa": o["s0_pa"],
                   "width_m": o["width_m"], "hole_diameter_m": o["hole_diameter_m"], "wall_grain_edge_m": hmin,
                   "failure_stress_pa": failed_at, "strength_bracket_pa": [stable, failed_at],
                   "strength_censored": failed_at is None, **elastic,
                   "collapse_criterion": "relaxation unsettled after relax_steps + collapse_steps and u_w jump in "
                                         "that increment > collapse_ratio x u_w before it, or u_w - k x u_w(first "
                                         "increment) > collapse_wall_fraction x radius at the k-th increment",
                   "steps": solver.steps, "failed_contacts": model.failed_counts(), "n_contacts": model.C,
                   "orientation": self.failure_statistics(asm, model.contact_states(), c, a),
                   "wall_time_s": time.time() - t_start}
        self.curves = rows
        if out is not None:
            self.capture(model, float(np.nextafter(rows["s0_pa"][-1], np.inf)), "final")
            self.write_series(out, asm)
            self.write(out, summary, rows)
        return summary

    def run_elastic(self, out=None, progress=True):
        """Stage 1 alone (the module docstring): the unbreakable copy loaded to s0, k0 s0, its
        tangential wall stress against Kirsch's infinite plate and against the finite plate's
        continuum field. Curves: every zone of the wall band by position angle (0 deg: the
        right sidewall, 90 deg: the crown), the model's, the plate's and Kirsch's hoop stress."""
        t_start = time.time()
        o = self.opts
        prog = Progress(progress)
        spec, tess, d2, hmin, c, a = self.geometry()
        elastic = self.elastic_check(spec, tess, d2, hmin, c, a, prog, keep_state=True)
        prog.done()
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **self.assemble(self.rock, spec, tess, d2).summary(), "options": o, "mode": "elastic",
                   "k0": o["k0"], "s0_pa": o["s0_pa"], "width_m": o["width_m"], "hole_diameter_m": o["hole_diameter_m"],
                   "wall_grain_edge_m": hmin, **elastic, "steps": elastic["elastic_steps"],
                   "wall_time_s": time.time() - t_start}
        if out is not None:
            out = pathlib.Path(out)
            asm, state = self.elastic_state
            vtu.Series(out).add(asm, state, 1.0, "final")
            self.write(out, summary, self.elastic_profile)
        return summary

    def run_srm(self, out=None, progress=True):
        """Time-independent test at the held boundary stresses: strength reduction (as the arch,
        thesis Sec. 5.2.2). The ramped and equilibrated model is the F = 1 state; each trial
        restores it, divides J_T, J_C and tan(phi) (peak and residual) of every sub-contact by F
        and relaxes. A trial fails by the collapse criterion of the creep and strength modes: the
        relaxation does not settle within ``relax_steps`` + ``collapse_steps`` and u_w grew by more
        than ``collapse_ratio`` x u_w at F = 1, or u_w exceeds ``collapse_wall_fraction`` x the
        radius. F doubles from ``srm_f_start`` while stable, then bisects to ``srm_tolerance``.
        The crack pattern is taken at the smallest failed F (``critical``)."""
        t_start = time.time()
        o = self.opts
        out = None if out is None else pathlib.Path(out)
        prog = Progress(progress)
        model, solver, asm, u_wall, (hmin, c, a), elastic = self.build_loaded_at_zero(prog)
        ramp = self.ramp(model, solver, prog)
        limit = o["collapse_wall_fraction"] * a
        uw_eq = u_wall()
        settled_eq, uw1 = relax_or_run_away(solver, o, u_wall, uw_eq, limit)
        failed_on_loading = wall_collapsed(o, settled_eq, uw1 - uw_eq, uw_eq, uw1, limit)
        objects = {"model": model, "solver": solver}
        eq = checkpoint.snapshot(objects)
        base = base_strengths(model)
        state_eq, uw_eq = model.contact_states(), u_wall()
        self.start_captures(keep=16)
        trials, caps = [], {}

        def trial(F):
            checkpoint.restore(objects, eq)
            reduce_strengths(model, base, F)
            steps0 = solver.steps
            solver.relax(o["creep_equilibrium_ratio"], o["relax_steps"])
            settled, uw = relax_or_run_away(solver, o, u_wall, u_wall(), limit)
            failed = wall_collapsed(o, settled, uw - uw_eq, uw_eq, uw, limit)
            st = model.contact_states()
            new = (st != 0) & (state_eq == 0)
            trials.append({"trial_factor": F, "failed": failed, "settled": bool(settled),
                           "steps": int(solver.steps - steps0), "wall_displacement_m": uw,
                           "unbalanced_ratio": solver.unbalanced_force_ratio(),
                           "new_failed_tension": int(np.sum(new & (st == 1))),
                           "new_failed_shear": int(np.sum(new & (st == 2))),
                           "failed_contacts": model.failed_counts(),
                           "orientation": self.failure_statistics(asm, st, c, a)})
            if out is not None:
                caps[F] = (failed, vtu.capture(model))
            prog.update(f"{self.name} k0 = {o['k0']:g} SRM F = {F:.4g}: {'failed' if failed else 'stable'}, "
                        f"u_w {uw:.3e} m, {trials[-1]['steps']} steps")
            return failed

        if failed_on_loading:
            res = {"factor_of_safety": None, "fos_bracket": [None, 1.0], "fos_censored": False, "order": []}
        else:
            res = strength_reduction(trial, o["srm_tolerance"], o["srm_f_start"], o["srm_f_max"])
        prog.done()
        hi = res["fos_bracket"][1]
        critical = next((t for t in trials if t["trial_factor"] == hi), None)
        stable = next((t for t in trials if t["trial_factor"] == res["fos_bracket"][0]), None)
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **asm.summary(), "options": o, "mode": "srm", "k0": o["k0"], "s0_pa": o["s0_pa"],
                   "width_m": o["width_m"], "hole_diameter_m": o["hole_diameter_m"], "wall_grain_edge_m": hmin,
                   "factor_of_safety": res["factor_of_safety"], "fos_bracket": res["fos_bracket"],
                   "fos_censored": res["fos_censored"], "srm_tolerance": o["srm_tolerance"],
                   "failed_on_loading": bool(failed_on_loading), **elastic, "ramp": ramp,
                   "failure_criterion": "relaxation unsettled after relax_steps + collapse_steps and u_w growth "
                                        "beyond the F = 1 state > collapse_ratio x u_w(F = 1), or u_w > "
                                        "collapse_wall_fraction x radius",
                   "reduced": "J_T, J_C, tan(phi) and residual J_T, J_C, tan(phi) of every sub-contact divided by F",
                   "wall_displacement_equilibrium_m": uw_eq, "failed_contacts_equilibrium":
                       {"tension": int(np.sum(state_eq == 1)), "shear": int(np.sum(state_eq == 2))},
                   "trials": trials, "n_contacts": model.C,
                   "failed_contacts": critical["failed_contacts"] if critical else model.failed_counts(),
                   "critical": critical, "last_stable": stable,
                   "orientation": critical["orientation"] if critical else None,
                   "steps": solver.steps, "wall_time_s": time.time() - t_start}
        rows = {"trial_factor": [t["trial_factor"] for t in trials], "failed": [int(t["failed"]) for t in trials],
                "steps": [t["steps"] for t in trials], "wall_displacement_m": [t["wall_displacement_m"] for t in trials],
                "monitor_increment_m": [t["wall_displacement_m"] - uw_eq for t in trials],
                "new_failed_tension": [t["new_failed_tension"] for t in trials],
                "new_failed_shear": [t["new_failed_shear"] for t in trials]}
        self.curves, self.trials = rows, trials
        if out is not None:
            checkpoint.restore(objects, eq)  # unreduced strengths: the F = 1 state
            self._captures.append((1.0, "F = 1 (equilibrium)", vtu.capture(model)))
            self.add_trial_captures(caps, hi)
            self.write_series(out, asm)
            self.write(out, summary, rows)
        return summary


def wall_collapsed(o, settled: bool, jump: float, ref: float, excess: float, limit: float) -> bool:
    """The collapse criterion of every mode: the relaxation did not settle and the wall
    displacement jumped by more than ``collapse_ratio`` x ``ref``, or its part ``excess`` beyond
    what is not collapse exceeds ``limit`` (a run-away)."""
    return bool((not settled and jump > o["collapse_ratio"] * ref) or excess > limit)


def wall_rms(u) -> float:
    """u_w: RMS of the opening-wall node displacements ``u`` relative to their mean (rigid) one."""
    return float(np.sqrt(np.mean(np.sum((u - u.mean(axis=0)) ** 2, axis=1))))


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None
