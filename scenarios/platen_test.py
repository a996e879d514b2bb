"""Platen-loaded lab tests: the shared loading loop of UCS, triaxial, Brazilian and CSTBD.

The platens move towards each other by a small increment (``sample_every`` steps at
``axial_strain_per_step``; with ``predictor=elastic``, every increment after the first is a
jump of the whole model by the last failure-free increment, scaled: ``Solver.predict``), then
are held while the model relaxes to equilibrium
(unbalanced force ratio below ``equilibrium_ratio`` and no contact failing), then one
sample is recorded. The run stops once the load has dropped ``post_peak_drop`` below the
peak or the strain is ``post_peak_strain`` past it. Subclasses build the specimen and its
loading and say what the load means (a stress, a tensile strength, a toughness).
"""
from __future__ import annotations

import math
import pathlib
import sys
import time

import numpy as np

from taichi_rock import checkpoint, io
from taichi_rock.analysis import energy
from taichi_rock.model import Model
from taichi_rock.solver import NumericalError, Solver

from .base import Option, Progress, Scenario

# how a run that went numerically unstable ends its ``stopped_by`` (before: no summary.json is written)
UNSTABLE_BEFORE_PEAK = "numerical instability before the peak"
UNSTABLE_AFTER_PEAK = "numerical instability after the peak"  # its pre-peak curve is complete

# a peak state that collapses when unloaded is passed over for the maximum before it, this many at most
PEAK_PROBE_TRIES = 4
# an unloading probe during which more than this fraction of the contacts failed at its start newly fail
# has left the elastic branch (near the peak, unloading breaks contacts that holding does not: docs/energy.md).
# 1 % rejected every probe but one on Coconino at the thesis resolution (s3 = 10 MPa: U_D at the peak +88 %);
# 5 % accepts one at 99.7 % of the peak (-12 %) and changes one peak result of docs/energy_probes.md
PROBE_MAX_FAILURES = 0.05
# each increment of a probe moves the platens back for this many x ``sample_every`` steps, then relaxes.
# No elastic-predictor jumps: jumping a damaged specimen by its last unloading increment breaks contacts
# that stepping does not (Coconino, thesis resolution, s3 = 10 MPa, probe at 200 MPa: E_u 20.1 GPa and
# nu_u 1.82 with jumps, 29.3 GPa and 0.49 stepping)
PROBE_INCREMENT = 2
PROBE_MAX_SAMPLES = 1000

# below this many grains across, columns of unbreakable grains can lock between the platens
MIN_GRAINS_ACROSS = 6.0

LOADING_OPTIONS = {
    "platen_friction_deg": Option(0.0, "platen-specimen friction angle", 0, 90, hi_open=True, unit="deg"),
    "axial_strain_per_step": Option(1e-7, "platen speed while moving (strain per mass-scaled step)", 0, 1e-4,
                                    lo_open=True),
    "sample_every": Option(250, "steps of platen motion per loading increment (one sample each)", 1, None),
    "equilibrium_ratio": Option(1e-4, "after each increment relax until the unbalanced force ratio is below "
                                "this and no contact fails (0: continuous loading)", 0, 1),
    "predictor": Option("elastic", "start of each increment after the first: 'elastic' jumps the model to the "
                        "last failure-free relaxed increment scaled to the new size (Solver.predict), 'off' moves "
                        "the platens for sample_every steps at axial_strain_per_step (needs equilibrium_ratio > 0)",
                        choices=("elastic", "off")),
    "max_relax_steps": Option(5000, "cap on relaxation steps per increment (reached only in a post-peak collapse)",
                              0, None),
    "refine_failures": Option(0.002, "halve the next increment (down to sample_every/8) when more than this "
                              "fraction of the contacts failed during the last one; double it back when none did",
                              0, 1),
    "max_axial_strain": Option(0.03, "stop at this platen strain", 0, 1, lo_open=True),
    "post_peak_drop": Option(0.3, "stop once the load has fallen this fraction below the peak", 0, 1,
                             lo_open=True, hi_open=True),
    "post_peak_strain": Option(2e-3, "or stop this far (strain) beyond the peak", 0, None, lo_open=True),
}

CURVE_COLUMNS = ("step", "axial_strain", "lateral_strain", "volumetric_strain", "load_n_per_m", "axial_stress_pa",
                 "failed_tension", "failed_shear", "unbalanced_ratio", "external_work_j_per_m",
                 "zone_strain_energy_j_per_m", "contact_strain_energy_j_per_m", "contact_dissipated_j_per_m",
                 "damping_dissipated_j_per_m", "kinetic_energy_j_per_m")


def unloading_table(probes) -> dict:
    """The branches of ``unload_probe`` as one table: columns ``probe``, ``from_sample`` and the curve columns."""
    keys = list(probes[0]["rows"])
    table = {"probe": [], "from_sample": [], **{k: [] for k in keys}}
    for i, p in enumerate(probes):
        n = len(p["rows"]["step"])
        table["probe"] += [i] * n
        table["from_sample"] += [p["summary"]["from_sample"]] * n
        for k in keys:
            table[k] += list(p["rows"][k])
    return table


class PlatenTest(Scenario):
    """Base for tests between two platens. Subclasses define ``build()`` returning
    (assembly, loading, length_m, width_m, lateral) and ``reduce(rows, peak_row)``."""

    stress_label = "stress"
    supports_effects = True

    def build(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def reduce(self, rows: dict, ipk: int) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def grains_across(self, asm, asm_summary=None) -> float:
        """Grains across the specimen's smallest dimension (a grain ~ a hexagon of the mean edge)."""
        edge = (asm_summary or asm.summary())["grain_edge_mean_m"]
        return min(self.width_m, self.length_m) / (math.sqrt(3.0) * edge) if edge > 0 else math.inf

    def stress_from_load(self, load_n_per_m: float) -> float:
        return load_n_per_m / self.width_m

    def confining_pa(self):
        """Lateral pressure during the axial loading [Pa] (unloading probes end near it)."""
        return 0.0

    def prepare(self, solver, model):
        """Stage before axial loading (e.g. hydrostatic confinement); default: nothing."""

    def move_platens(self, solver, speed):
        solver.set_platen_velocity(0, 0.5 * speed)
        solver.set_platen_velocity(1, 0.5 * speed)

    def gauge_nodes(self, asm):
        """(bottom, top) node ids whose mean vertical displacement is the specimen's own axial strain
        (a gauge on the specimen, free of the platen springs), or None where the test has none."""
        return None

    def curve_columns(self):
        return CURVE_COLUMNS + (("specimen_axial_strain",) if self._gauge is not None else ())

    def measure(self, solver, model) -> dict:
        """One sample of the curve columns at the present state (plus ``_failed``, the counts)."""
        ea = (solver.platen_level(0) + solver.platen_level(1) - self._lvl0) / self.length_m
        x = model.positions() if (self._lateral is not None or self._gauge is not None) else None
        ref = self.assembly.node_ref
        el = 0.0
        if self._lateral is not None:
            left, right = self._lateral
            el = ((x[right, 0] - ref[right, 0]).mean() - (x[left, 0] - ref[left, 0]).mean()) / self.width_m
        load = 0.5 * (solver.platen_load(0) + solver.platen_load(1))
        e = solver.energies()
        fc = model.failed_counts()
        m = {"step": solver.steps, "axial_strain": ea, "lateral_strain": el, "volumetric_strain": ea - el,
             "load_n_per_m": load, "axial_stress_pa": self.stress_from_load(load), "failed_tension": fc["tension"],
             "failed_shear": fc["shear"], "unbalanced_ratio": solver.unbalanced_force_ratio(),
             "external_work_j_per_m": e["external_work"], "zone_strain_energy_j_per_m": e["zone_strain"],
             "contact_strain_energy_j_per_m": e["contact_strain"],
             "contact_dissipated_j_per_m": e["contact_dissipated"],
             "damping_dissipated_j_per_m": e["damping_dissipated"], "kinetic_energy_j_per_m": e["kinetic"],
             "_failed": fc}
        if self._gauge is not None:
            bot, top = self._gauge
            m["specimen_axial_strain"] = -((x[top, 1] - ref[top, 1]).mean()
                                           - (x[bot, 1] - ref[bot, 1]).mean()) / self.length_m
        return m

    def unload_probe(self, solver, model, sample: int, speed: float, objects: dict):
        """Unload a copy of the present state quasi-statically until the deviatoric stress is 2 %
        of its start (or the platens lose contact), in relaxed increments, then put the state
        back exactly as it was.

        Each increment moves the platens back at ``speed`` for ``PROBE_INCREMENT`` x
        ``sample_every`` steps, then relaxes. Where more than ``PROBE_MAX_FAILURES`` of the
        contacts failed at its start have newly failed, the branch ends; if that happens before
        half of the deviatoric stress is off, the state was not a stable equilibrium (at the peak
        the next increment of loading collapses, and so does unloading) and the probe gives None.
        Returns {"rows", "summary"}: the branch and its unloading modulus and Poisson's ratio
        (``energy.unloading_constants``)."""
        o = self.opts
        snap = checkpoint.snapshot(objects)
        try:
            s3 = self.confining_pa()
            ratio = o["equilibrium_ratio"] or 1e-4
            first = self.measure(solver, model)
            rows = {k: [v] for k, v in first.items() if k != "_failed"}
            q0 = first["axial_stress_pa"] - s3
            failed0, steps = solver.n_failed(), 0
            if q0 <= 0:
                return None
            n_inc = PROBE_INCREMENT * int(o["sample_every"])
            while True:
                self.move_platens(solver, -speed)
                solver.advance(n_inc)
                self.move_platens(solver, 0.0)
                steps += n_inc + solver.relax(ratio, o["max_relax_steps"], watch_failures=False)
                m = self.measure(solver, model)
                q = m["axial_stress_pa"] - s3
                if solver.n_failed() - failed0 > PROBE_MAX_FAILURES * max(failed0, 1):
                    if q > 0.5 * q0:
                        return None  # damage grows while unloading: a collapse, not an elastic branch
                    break  # unloading cracks near the end: the branch stops before them
                for k in rows:
                    rows[k].append(m[k])
                if q <= 0.02 * q0 or m["load_n_per_m"] <= 0 or len(rows["step"]) > PROBE_MAX_SAMPLES:
                    break
        finally:
            checkpoint.restore(objects, snap)
        strain = rows.get("specimen_axial_strain", rows["axial_strain"])
        E_u, nu_u = energy.unloading_constants(strain, rows["lateral_strain"], rows["axial_stress_pa"])
        summ = {"from_sample": int(sample), "axial_stress_pa": float(first["axial_stress_pa"]),
                "unloading_modulus_pa": E_u, "unloading_poisson_ratio": nu_u,
                "end_axial_stress_pa": float(rows["axial_stress_pa"][-1]), "samples": len(rows["step"]),
                "steps": int(steps), "strain_source": "specimen" if "specimen_axial_strain" in rows else "platens"}
        return {"rows": rows, "summary": summ}

    def run(self, out=None, progress=True, on_sample=None):
        self.init_runtime()
        t_start = time.time()
        o = self.opts
        if self.precision == "f32" and o["equilibrium_ratio"] > 0:
            print("warning: f32 round-off keeps the unbalanced force ratio above ~1e-4, so every increment runs to "
                  "max_relax_steps and contacts fail early (coarse Coconino UCS: peak ~18 % low after >900,000 "
                  "steps, docs/performance.md); use f64 for quasi-static tests", file=sys.stderr)
        asm, loading, self.length_m, self.width_m, lateral = self.build()
        t_build = time.time() - t_start
        asm_summary = asm.summary()
        across = self.grains_across(asm, asm_summary)
        if across < MIN_GRAINS_ACROSS:
            print(f"warning: only {across:.1f} grains across the specimen's {min(self.width_m, self.length_m) * 1e3:.1f} "
                  f"mm (fewer than {MIN_GRAINS_ACROSS}): a few columns of unbreakable grains can lock between the "
                  "platens and carry the load elastically far beyond the rock's strength (LdB at 'coarse': 4.7 "
                  "across, >1.7 GPa); use a finer resolution", file=sys.stderr)
        model = Model(asm, loading, self.settings)
        self.apply_effects(model)
        solver = Solver(model)
        self.model, self.solver, self.assembly = model, solver, asm
        self.prepare(solver, model)
        L = self.length_m
        speed = o["axial_strain_per_step"] * L * (1.0 if self.settings.mass_scaling else 1.0 / model.dt[None])
        self._lvl0 = solver.platen_level(0) + solver.platen_level(1)
        self._lateral, self._gauge = lateral, self.gauge_nodes(asm)
        rows = {k: [] for k in self.curve_columns()}
        probe_every, probe_peak = float(o.get("unload_probe_every_pa", 0.0)), bool(o.get("unload_probe_peak", False))
        probes, next_probe, maxima = [], probe_every, []
        objects = {"model": model, "solver": solver}
        prog = Progress(progress)
        self.start_captures()
        peak, ipk, eps_peak = -np.inf, 0, 0.0
        t_steps, compiled_at = 0.0, None
        n_max = int(o["sample_every"])
        n_move, n_min = n_max, max(1, n_max // 8)
        unstable, unstable_before_peak = None, False
        mode = o["predictor"] if o["equilibrium_ratio"] > 0 else "off"
        n_shape = None
        if mode == "elastic":
            solver.mark_equilibrium(0)
        while True:
            ts = time.time()
            failed_before = solver.n_failed()
            settled = False
            if mode == "elastic" and n_shape is not None:
                solver.predict(n_move / n_shape)
                # the jump broke nothing and landed in equilibrium: nothing to relax
                settled = solver.n_failed() == failed_before and \
                    solver.unbalanced_force_ratio() < o["equilibrium_ratio"]
            else:
                self.move_platens(solver, speed)
                solver.advance(n_move)
            if o["equilibrium_ratio"] > 0 and not settled:
                self.move_platens(solver, 0.0)
                floor = (1 - o["post_peak_drop"]) * peak if peak > 0 else -np.inf  # the collapse ends the test
                solver.relax(o["equilibrium_ratio"], o["max_relax_steps"], load_floor=floor)
            new_failures = solver.n_failed() - failed_before
            if mode == "elastic":  # keep the shape of the last increment that broke nothing
                solver.mark_equilibrium(int(new_failures == 0))
                if new_failures == 0:
                    n_shape = n_move
            if new_failures > o["refine_failures"] * model.C:
                n_move = max(n_min, n_move // 2)  # damage is growing: smaller increments
            elif new_failures == 0:
                n_move = min(n_max, 2 * n_move)
            t_steps += time.time() - ts
            compiled_at = compiled_at if compiled_at is not None else time.time() - ts
            try:
                solver.check_health(out)
            except NumericalError as err:
                # keep what was measured and say why it stopped; before the peak the run still fails (the
                # peak is only a lower bound), after it (the load has already dropped) the test is complete
                if not rows["load_n_per_m"]:
                    raise
                unstable = str(err)
                unstable_before_peak = not (peak > 0 and rows["load_n_per_m"][-1] < peak)
                break
            m = self.measure(solver, model)
            for k in rows:
                rows[k].append(m[k])
            ea, load, sa, fc = m["axial_strain"], m["load_n_per_m"], m["axial_stress_pa"], m["_failed"]
            if probe_every > 0 and sa >= next_probe and load > peak:  # on the way up: probe, then go on
                pr = self.unload_probe(solver, model, len(rows["step"]) - 1, speed, objects)
                if pr is not None:
                    probes.append(pr)
                while next_probe <= sa:
                    next_probe += probe_every
            if load > peak:
                peak, ipk, eps_peak = load, len(rows["step"]) - 1, ea
                if probe_peak:  # the last few maxima: the peak itself may be a state about to collapse
                    maxima = (maxima + [(ipk, checkpoint.snapshot(objects))])[-PEAK_PROBE_TRIES:]
                if out is not None:
                    self.capture(model, ea, "peak", peak=True)
            if out is not None:
                self.capture(model, ea, f"{self.stress_label} {sa / 1e6:.1f} MPa")
            frac = min(1.0, ea / max(eps_peak * 1.3, 1e-12)) if peak > 0 else None
            prog.update(f"{self.name} step {solver.steps:7d}  strain {ea * 1e3:6.3f}e-3  {self.stress_label} "
                        f"{sa / 1e6:7.2f} MPa  peak {self.stress_from_load(peak) / 1e6:7.2f} MPa  failed "
                        f"{fc['tension'] + fc['shear']:5d}", frac)
            if on_sample:
                on_sample(solver, rows)
            post = peak > 0 and ea > eps_peak and (load < (1 - o["post_peak_drop"]) * peak
                                                   or ea > eps_peak + o["post_peak_strain"])
            if post or ea >= o["max_axial_strain"]:
                break
        prog.done()
        if maxima and not unstable_before_peak:  # probe the peak (or the last stable maximum before it)
            end_snap = checkpoint.snapshot(objects)
            for k, snap in reversed(maxima):
                checkpoint.restore(objects, snap)
                pr = self.unload_probe(solver, model, k, speed, objects)
                if pr is not None:
                    probes.append(pr)
                    break
            checkpoint.restore(objects, end_snap)
        wall = time.time() - t_start
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **asm_summary, "grains_across": across, "minerals": [m.name for m in self.rock.minerals], "options": o,
                   "effects": self.effects,
                   "steps": solver.steps, "wall_time_s": wall, "build_time_s": t_build, "stepping_time_s": t_steps,
                   "step_time_s": t_steps / max(solver.steps, 1), "first_batch_time_s_incl_compile": compiled_at,
                   "peak_load_n_per_m": peak, "axial_strain_at_peak": eps_peak, "step_at_peak": rows["step"][ipk],
                   **self.reduce(rows, ipk),
                   **({"unload_probes": [p["summary"] for p in probes]} if probes else {}),
                   "failed_contacts": model.failed_counts(), "energy_j_per_m": solver.energies(),
                   "mass_scaling": self.settings.mass_scaling, "arch": self.arch, "precision": self.precision,
                   "stopped_by": (f"{UNSTABLE_BEFORE_PEAK if unstable_before_peak else UNSTABLE_AFTER_PEAK}: "
                                  f"{unstable}") if unstable else
                   "post-peak drop" if rows["load_n_per_m"][-1] < (1 - o["post_peak_drop"]) * peak
                   else "post-peak strain" if ea > eps_peak + o["post_peak_strain"] else "max_axial_strain"}
        self.curves = rows
        if out is not None:
            self.capture(model, ea + 1e-12, "final")
            self.write_series(out, asm)
            if unstable_before_peak:  # keep the curves, but nothing that looks like a finished run
                io.write_curves(pathlib.Path(out) / "curves.csv", rows)
                io.write_json(pathlib.Path(out) / "partial.json", {"partial": True, **summary})
            else:
                self.write(out, summary, rows)
                if probes:
                    io.write_curves(pathlib.Path(out) / "unloading.csv", unloading_table(probes))
        if unstable_before_peak:
            where = (f"; the curves measured up to it are in {out}/curves.csv and partial.json"
                     if out is not None else "")
            raise NumericalError(f"{unstable}{where} (its peak is only a lower bound)")
        return summary
