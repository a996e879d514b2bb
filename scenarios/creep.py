"""Creep tests: a specimen held at a constant load, damaged by subcritical crack growth at
its contacts until it can no longer carry the load (thesis Sections 4.5.1 and 4.6.2).

``creep-ucs`` (uniaxial compressive creep) and ``creep-cstbd`` (CSTBD Mode-I crack growth
test). Protocol:

1. The short-term strength of the same specimen: ``short_term_load_n_per_m`` if given
   (e.g. the mean of a seed sweep, as the thesis's load ratios are to the mean strength),
   else measured first by the time-independent test on the same specimen (same rock, seed,
   resolution), written to ``OUT/short-term`` and reused on a rerun.
2. Both platens are servo-controlled to the target load ``load_ratio`` x strength, ramped
   in 20 increments with mechanical equilibrium after each.
3. Creep steps (``taichi_rock.creep``) alternate with relaxation under the servo-held load.
   Failure ("the specimen can no longer resist the load and an abrupt increase in strain
   is observed", Section 4.5.1): after a creep step the relaxation does not settle within
   ``relax_steps``; it is then continued up to ``collapse_steps`` and the specimen has
   failed if the strain grew by more than ``collapse_strain_ratio`` x the strain at the
   start of creep, or the servo cannot hold 80 % of the target load. Reaching ``t_max_s``
   first gives a censored lifetime (a lower bound, as the lab values marked +).

Curves: time, axial and lateral strain, load, failed contacts and the damage index
Dn(t) = Nc(t)/Nc(tf) (Eq. 4.18). The summary holds the lifetime, censoring, the law and its
parameters, and the creep stages (``taichi_rock.analysis.creep_stages``).

Long runs checkpoint every ``checkpoint_every_s`` wall seconds into OUT/checkpoint.npz
(atomically); Ctrl-C writes a checkpoint and the partial curves before stopping, and
``resume=true`` (CLI ``--resume OUT``) continues bit-for-bit on the CPU.
"""
from __future__ import annotations

import json
import math
import pathlib
import signal
import time

import numpy as np

from taichi_rock import checkpoint, io
from taichi_rock.analysis.creep_stages import creep_stages, damage_index
from taichi_rock.gap import effects as gap_effects
from taichi_rock.creep import Creep, law_from_preset, run_to_failure
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver

from .base import Option, Progress
from .compression import UniaxialCompression
from .disc import CSTBD

CREEP_OPTIONS = {
    "load_ratio": Option(0.9, "constant load / short-term strength of the same specimen type", 0, 2,
                         lo_open=True),
    "short_term_load_n_per_m": Option(0.0, "short-term peak load; 0: measure it first on the same specimen",
                                      0, None, unit="N/m"),
    "law": Option("auto", "subcritical parameter set of the rock preset (auto: HC-1, else creep-hc)"),
    "law_overrides": Option("", "comma list param=value replacing parameters of the law set"),
    "k_ic_pa_sqrt_m": Option(0.93e6, "K_Ic for a Charles set that gives none (Kirchberg II UDEC value)",
                             0, None, lo_open=True, unit="Pa m^0.5"),
    "k_iic_pa_sqrt_m": Option(0.96e6, "K_IIc for a Charles set that gives none", 0, None, lo_open=True,
                              unit="Pa m^0.5"),
    "scheme": Option("error-controlled", "time-step scheme: error-controlled or thesis (Eq. 4.17)"),
    "tolerance": Option(0.02, "error-controlled: largest RK4 step in ln(a) for cracks not failing", 0, 1,
                        lo_open=True, hi_open=True),
    "t_max_s": Option(1e10, "time limit; a run reaching it is censored", 0, None, lo_open=True, unit="s"),
    "dt_min_s": Option(1e-5, "Eq. 4.17: minimum time step", 0, None, lo_open=True, unit="s"),
    "dt_max_s": Option(1e3, "Eq. 4.17: maximum time step", 0, None, lo_open=True, unit="s"),
    "creep_equilibrium_ratio": Option(1e-4, "relaxation after a creep step: unbalanced force ratio", 0, 1,
                                      lo_open=True),
    "relax_steps": Option(20000, "relaxation after a creep step: step cap", 1, None),
    "collapse_steps": Option(60000, "further relaxation that decides whether the specimen collapses", 0, None),
    "collapse_strain_ratio": Option(0.2, "failure: strain jump in one creep step over the creep-start strain",
                                    0, None, lo_open=True),
    "max_creep_steps": Option(100000, "cap on creep steps (then censored)", 1, None),
    "checkpoint_every_s": Option(60.0, "wall seconds between checkpoints (0: none)", 0, None, unit="s"),
    "resume": Option(False, "continue from OUT/checkpoint.npz"),
    "stop_after_creep_steps": Option(0, "checkpoint and stop after this many creep steps (0: run to the end), "
                                     "e.g. to fit a batch-queue time limit", 0, None),
}


class RunInterrupted(KeyboardInterrupt):
    """The run stopped at a consistent state and left a checkpoint to resume from."""

AUTO_LAWS = ("HC-1", "creep-hc")


class CreepTest:
    """Mixin turning a platen test into its creep test (listed first among the bases)."""

    curve_columns = ("time_s", "creep_step", "step", "axial_strain", "lateral_strain", "load_n_per_m",
                     "stress_pa", "failed_tension", "failed_shear")

    # ------------------------------------------------------------ set-up
    def short_term(self, out):
        """(peak load N/m, how it was obtained)."""
        o = self.opts
        if o["short_term_load_n_per_m"] > 0:
            return o["short_term_load_n_per_m"], "given (option short_term_load_n_per_m)"
        cls = self.short_term_cls
        folder = None if out is None else out / "short-term"
        if folder is not None and (folder / "summary.json").exists():
            s = json.loads((folder / "summary.json").read_text())
            return s["peak_load_n_per_m"], f"measured on the same specimen ({folder}, reused)"
        opts = {k: v for k, v in o.items() if k in cls.options}
        sc = cls(rock=self.rock, seed=self.seed - gap_effects.seed_offset(self.effects), resolution=self.resolution,
                 options=opts, settings=self.settings, arch=self.arch, precision=self.precision, effects=self.effects)
        s = sc.run(out=folder, progress=self._progress)
        return s["peak_load_n_per_m"], "measured on the same specimen (same rock, seed, resolution)"

    def law(self):
        o = self.opts
        name = o["law"]
        if name == "auto":
            name = next((n for n in AUTO_LAWS if n in self.rock.subcritical), None)
            if name is None:
                raise ParameterError(f"rock {self.rock.name!r} has no creep parameter set {AUTO_LAWS}; give "
                                     f"--set law=NAME from {sorted(self.rock.subcritical)}")
        self.law_name = name
        law = law_from_preset(self.rock, name, o["law_overrides"], o["k_ic_pa_sqrt_m"], o["k_iic_pa_sqrt_m"])
        return gap_effects.apply_law(law, self.effects)

    def lateral_nodes(self, asm, lateral):
        """(left, right) nodes whose mean x gives the lateral strain: the specimen's sides, or
        for a disc the rim nodes within 10 deg of the horizontal diameter."""
        if lateral is not None:
            return lateral
        rim = asm.nodes_tagged("rim")
        xy = asm.node_ref[rim] - asm.node_ref[rim].mean(axis=0)
        near = np.abs(xy[:, 1]) <= np.sin(np.radians(10)) * np.hypot(xy[:, 0], xy[:, 1])
        return rim[near & (xy[:, 0] < 0)], rim[near & (xy[:, 0] > 0)]

    # ------------------------------------------------------------ run
    def run(self, out=None, progress=True):
        self.init_runtime()
        t_start = time.time()
        o = self.opts
        self._progress = progress
        if o["scheme"] not in ("error-controlled", "thesis"):
            raise ParameterError(f"option scheme = {o['scheme']!r}; valid: error-controlled, thesis")
        out = None if out is None else pathlib.Path(out)
        law = self.law()
        ckpt = None if out is None else out / "checkpoint.npz"
        if o["resume"] and (ckpt is None or not ckpt.exists()):
            raise ParameterError(f"resume: no checkpoint in {out} (option resume needs a folder with checkpoint.npz)")
        p_st, st_source = self.short_term(out)
        target = o["load_ratio"] * p_st
        asm, loading, L, W, lateral = self.build()
        self.length_m, self.width_m = L, W
        model = Model(asm, loading, self.settings)
        self.apply_effects(model)
        solver = Solver(model)
        creep = Creep(model, law, seed=self.seed, tolerance=o["tolerance"])
        self.model, self.solver, self.creep, self.assembly = model, solver, creep, asm
        objects = {"model": model, "solver": solver, "creep": creep}
        left, right = self.lateral_nodes(asm, lateral)
        x0l, x0r = asm.node_ref[left, 0].mean(), asm.node_ref[right, 0].mean()
        lvl0 = solver.platen_level(0) + solver.platen_level(1)
        prog = Progress(progress)
        self.start_captures()

        def strains():
            x = model.positions()
            ea = (solver.platen_level(0) + solver.platen_level(1) - lvl0) / L
            el = ((x[right, 0].mean() - x0r) - (x[left, 0].mean() - x0l)) / (x0r - x0l)
            return ea, el

        def load():
            return 0.5 * (solver.platen_load(0) + solver.platen_load(1))

        if o["resume"]:
            st = checkpoint.load(ckpt, objects)
            rows, loop, creep.time, eps0 = st["rows"], st["loop"], st["time"], st["eps0"]
            resumed_at = creep.time
        else:
            gain = 1.0 / (4.0 * float(model.plat_kp[0]) * W)
            vmax = 1e-6 * L
            for k in range(1, 21):  # ramp the servo target, equilibrium after each increment
                for p in (0, 1):
                    solver.set_platen_servo(p, target * k / 20, gain, vmax)
                solver.relax(o["creep_equilibrium_ratio"], o["relax_steps"])
                prog.update(f"{self.name} loading to {o['load_ratio']:.3f} x {p_st:.4g} N/m: {load():.4g} N/m")
            rows = {k: [] for k in self.curve_columns}
            loop, eps0, resumed_at = None, strains()[0], None
        state = {"last_eps": rows["axial_strain"][-1] if rows["axial_strain"] else eps0}

        def record(n):
            ea, el = strains()
            fc = model.failed_counts()
            P = load()
            vals = (creep.time, n, solver.steps, ea, el, P, self.stress_from_load(P), fc["tension"], fc["shear"])
            for k, v in zip(self.curve_columns, vals):
                rows[k].append(float(v) if k != "creep_step" and k != "step" else int(v))
            return ea

        def collapsed(s, c):
            ea = strains()[0]
            if s.unbalanced_force_ratio() > o["creep_equilibrium_ratio"] and o["collapse_steps"] > 0:
                done = 0
                while done < o["collapse_steps"]:
                    done += s.relax(o["creep_equilibrium_ratio"], min(5000, o["collapse_steps"] - done))
                    ea = strains()[0]
                    if ea - state["last_eps"] > o["collapse_strain_ratio"] * eps0 or \
                            s.unbalanced_force_ratio() <= o["creep_equilibrium_ratio"]:
                        break
            jump = ea - state["last_eps"]
            state["last_eps"] = ea
            return jump > o["collapse_strain_ratio"] * eps0 or load() < 0.8 * target

        ckpts = CreepCheckpoints(o, out, objects, rows, creep, self.name, lambda: {"eps0": eps0, "seed": self.seed})

        def on_step(s, c, loop_state):
            n_failed = rows["failed_tension"][-1] + rows["failed_shear"][-1] if rows["step"] else 0
            record(loop_state["n"])
            if out is not None and rows["failed_tension"][-1] + rows["failed_shear"][-1] > n_failed:
                self.capture(model, c.time, f"t = {c.time:.3g} s")
            ckpts.after_step(loop_state)
            fc = rows["failed_tension"][-1] + rows["failed_shear"][-1]
            prog.update(f"{self.name} t = {c.time:.3e} s  strain {rows['axial_strain'][-1] * 1e3:.4f}e-3  "
                        f"failed {fc}/{model.C}", min(1.0, math.log10(1 + c.time) / math.log10(1 + o["t_max_s"])))

        if loop is None:
            solver.relax(o["creep_equilibrium_ratio"], o["relax_steps"])
            record(0)
            if out is not None:
                self.capture(model, 0.0, "loaded")
            loop = {"n": 0, "dt_th": o["dt_min_s"], "mech0": solver.steps}
        with ckpts.sigint:
            res = creep_to_failure(solver, creep, collapsed, o, on_step, loop)
        record(res["creep_steps"])
        prog.done()
        nf = np.array(rows["failed_tension"]) + np.array(rows["failed_shear"])
        rows["damage_index"] = list(damage_index(nf))
        stages = creep_stages(rows["time_s"], rows[self.stage_curve])
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   **asm.summary(), "options": o, "load_ratio": o["load_ratio"],
                   "short_term_load_n_per_m": p_st, "short_term_source": st_source, "load_n_per_m": target,
                   "stress_pa": self.stress_from_load(target), "law": law.law, "law_set": self.law_name,
                   "law_parameters": {k: getattr(law, k) for k in law.__dataclass_fields__}, **res,
                   "scheme": o["scheme"], "creep_strain_start": eps0, "stages": stages,
                   "failed_contacts": model.failed_counts(), "resumed_at_s": resumed_at,
                   "wall_time_s": time.time() - t_start}
        self.curves = rows
        if out is not None:
            self.capture(model, float(np.nextafter(creep.time, np.inf)), "final")
            self.write_series(out, asm)
            self.write(out, summary, rows)
            ckpts.done()
        return summary


def _main_thread():
    import threading
    return threading.current_thread() is threading.main_thread()


def relax_or_run_away(solver, o, measure, value, limit):
    """After a creep step: if the model has not settled, relax it in chunks of 5000 steps up to
    ``collapse_steps``, stopping early once it settles (unbalanced force ratio below
    ``creep_equilibrium_ratio``) or ``measure()`` exceeds ``limit`` (a run-away).
    ``value`` is ``measure()`` before; returns (settled, latest value)."""
    settled = solver.unbalanced_force_ratio() <= o["creep_equilibrium_ratio"]
    if not settled and o["collapse_steps"] > 0:
        done = 0
        while done < o["collapse_steps"]:
            done += solver.relax(o["creep_equilibrium_ratio"], min(5000, o["collapse_steps"] - done))
            value = measure()
            if value > limit:
                break
            if solver.unbalanced_force_ratio() <= o["creep_equilibrium_ratio"]:
                settled = True
                break
    return settled, value


class CreepCheckpoints:
    """Checkpoints of a creep loop: every ``checkpoint_every_s`` wall seconds, on Ctrl-C and
    after ``stop_after_creep_steps`` (then the run stops with :class:`RunInterrupted`). Called
    only at consistent states (after a creep step's relaxation); ``state()`` returns the
    scenario's own JSON-able state that resuming needs."""

    def __init__(self, opts, out, objects, rows, creep, name, state):
        self.o, self.out, self.objects, self.rows, self.creep, self.name = opts, out, objects, rows, creep, name
        self.path = None if out is None else out / "checkpoint.npz"
        self.state = state
        self.last_wall = time.time()
        self.sigint = SigintFlag()

    def save(self, loop_state):
        if self.path is None:
            return
        checkpoint.save(self.path, self.objects, {"rows": self.rows, "loop": loop_state, "time": self.creep.time,
                                                  "scenario": self.name, **self.state()})
        io.write_curves(self.out / "curves.csv", self.rows)  # partial results; summary.json only when complete
        io.write_json(self.out / "partial.json", {"scenario": self.name, "partial": True, "time_s": self.creep.time,
                                                  "creep_steps": loop_state["n"], "checkpoint": str(self.path)})

    def after_step(self, loop_state):
        o, now = self.o, time.time()
        if o["checkpoint_every_s"] > 0 and now - self.last_wall >= o["checkpoint_every_s"]:
            self.save(loop_state)
            self.last_wall = now
        stop = o["stop_after_creep_steps"] and loop_state["n"] >= o["stop_after_creep_steps"]
        if self.sigint.raised or stop:
            self.save(loop_state)
            raise RunInterrupted(f"{'stopped' if stop else 'interrupted'} at creep step {loop_state['n']}, "
                                 f"t = {self.creep.time:.4g} s; checkpoint in {self.path}"
                                 + (f" (resume with: taichi-rock run --resume {self.out})" if self.path else ""))

    def done(self):
        """The run is complete: its results replace the checkpoint."""
        if self.out is not None:
            for f in (self.path, self.out / "partial.json"):
                if f.exists():
                    f.unlink()


class SigintFlag:
    """While active, Ctrl-C only sets ``raised``; the creep loop checks it at its next
    consistent state, writes a checkpoint and stops (see ``creep_to_failure``)."""

    def __init__(self):
        self.raised = False

    def __enter__(self):
        self._old = signal.signal(signal.SIGINT, self._handler) if _main_thread() else None
        return self

    def _handler(self, signum, frame):
        self.raised = True

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def creep_to_failure(solver, creep, failed, o, on_step, loop):
    """``run_to_failure`` with the creep options ``o`` of CREEP_OPTIONS."""
    return run_to_failure(solver, creep, failed, o["t_max_s"], scheme=o["scheme"],
                          relax_ratio=o["creep_equilibrium_ratio"], relax_steps=o["relax_steps"],
                          dt_min=o["dt_min_s"], dt_max=o["dt_max_s"], on_step=on_step,
                          max_creep_steps=o["max_creep_steps"], loop=loop)


class CreepUCS(CreepTest, UniaxialCompression):
    name = "creep-ucs"
    description = "uniaxial compressive creep at a load ratio: strain and damage vs time, lifetime (Sec. 4.5.1)"
    options = {**UniaxialCompression.options, **CREEP_OPTIONS}
    short_term_cls = UniaxialCompression
    stage_curve = "axial_strain"


class CreepCSTBD(CreepTest, CSTBD):
    name = "creep-cstbd"
    description = "CSTBD Mode-I crack growth (creep) test at a load ratio: lifetime (Sec. 4.6.2.1, Table 4.4)"
    options = {**CSTBD.options,
               "diameter_m": Option(0.075, "disc diameter (Table 4.4: 75 mm)", 0, None, lo_open=True, unit="m"),
               "alpha": Option(0.61, "a/R (Table 4.4: 2a = 45.5 mm of 75 mm)", 0, 1, lo_open=True, hi_open=True),
               **CREEP_OPTIONS}
    short_term_cls = CSTBD
    stage_curve = "lateral_strain"  # the disc widens as the crack opens (Fig. 4.32)
