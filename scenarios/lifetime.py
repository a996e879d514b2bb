"""Single-contact-line lifetime tests (thesis Section 4.3, Fig. 4.6, Table 4.1).

A 25 mm wide, 50 mm long specimen of two blocks joined by a horizontal contact line at
mid-height; the line is divided into sub-contacts of the zone size d2. The bottom block is
held. ``tension-lifetime``: a constant tensile stress on the top face. ``shear-lifetime``: a
constant horizontal shear traction on the top face (the top face is held vertically, so the
upper block slides without rotating): a load-controlled equivalent of the thesis's servo that
keeps the mean shear stress on the line constant. Both report the lifetime (time until
every sub-contact of the line has failed) or a censored lower bound at ``t_max_s``.
"""
from __future__ import annotations

import time

import numpy as np

from taichi_rock import geometry
from taichi_rock.creep import Creep, law_from_preset, run_to_failure
from taichi_rock.geometry.topology import PINNED, Tessellation
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver

from .base import Option, Progress, Scenario


class TensionLifetime(Scenario):
    name = "tension-lifetime"
    description = "two blocks joined by one contact line under constant tension: lifetime (Fig. 4.6a)"
    options = {
        "width_m": Option(0.025, "specimen width (length of the contact line)", 0, None, lo_open=True, unit="m"),
        "height_m": Option(0.05, "specimen length", 0, None, lo_open=True, unit="m"),
        "stress_pa": Option(8e6, "constant stress on the top face (tension or shear)", 0, None, lo_open=True,
                            unit="Pa"),
        "law": Option("single-contact-tension", "subcritical parameter set of the rock preset"),
        "k_ic_pa_sqrt_m": Option(0.6e6, "K_Ic for Charles when the preset gives none (not in the thesis text)",
                                 0, None, lo_open=True, unit="Pa m^0.5"),
        "k_iic_pa_sqrt_m": Option(0.6e6, "K_IIc for Charles when the preset gives none", 0, None, lo_open=True,
                                  unit="Pa m^0.5"),
        "law_overrides": Option("", "comma list param=value replacing parameters of the law set"),
        "scheme": Option("error-controlled", "time-step scheme: error-controlled or thesis (Eq. 4.17)"),
        "tolerance": Option(0.02, "error-controlled: largest RK4 step in ln(a) for cracks not failing", 0, 1,
                            lo_open=True, hi_open=True),
        "t_max_s": Option(1e13, "time limit; a run reaching it is censored", 0, None, lo_open=True, unit="s"),
        "dt_min_s": Option(1e-5, "Eq. 4.17: minimum time step", 0, None, lo_open=True, unit="s"),
        "dt_max_s": Option(1e2, "Eq. 4.17: maximum time step", 0, None, lo_open=True, unit="s"),
    }
    shear = False

    def law(self):
        o = self.opts
        return law_from_preset(self.rock, o["law"], o["law_overrides"], o["k_ic_pa_sqrt_m"], o["k_iic_pa_sqrt_m"])

    def build(self):
        o = self.opts
        W, H = o["width_m"], o["height_m"]
        V = np.array([[0, 0], [W, 0], [W, 0.5 * H], [0, 0.5 * H], [W, H], [0, H]], float)
        tess = Tessellation(V, [np.array([0, 1, 2, 3]), np.array([3, 2, 4, 5])], np.full(6, PINNED, np.int8))
        d2 = self.rock.zone_edge_m or self.rock.grain_edge_m
        asm = geometry.assemble(geometry.rectangle(W, H), self.rock, tess, self.seed, d2)
        fixed = {int(i): 3 for i in np.nonzero(asm.node_grain == 0)[0]}
        if self.shear:
            fixed.update({int(i): 2 for i in asm.nodes_tagged("top")})
        return asm, Loading(pressures={"top": 0.0}, tractions={"top": (0.0, 0.0)}, fixed=fixed)

    def apply(self, model, fraction):
        s = self.opts["stress_pa"] * fraction
        if self.shear:
            model.set_traction("top", (s, 0.0))
        else:
            model.set_pressure("top", -s)

    def run(self, out=None, progress=True):
        self.init_runtime()
        t0 = time.time()
        o = self.opts
        if o["scheme"] not in ("error-controlled", "thesis"):
            raise ParameterError(f"option scheme = {o['scheme']!r}; valid: error-controlled, thesis")
        law = self.law()
        asm, loading = self.build()
        model = Model(asm, loading, self.settings)
        solver = Solver(model)
        for k in range(1, 21):  # apply the load gradually, then hold it
            self.apply(model, k / 20)
            solver.relax(1e-7, 2000)
        creep = Creep(model, law, seed=self.seed, tolerance=o["tolerance"])
        rows = {"time_s": [], "failed_tension": [], "failed_shear": [], "top_displacement_m": []}
        prog = Progress(progress)
        top = asm.nodes_tagged("top")

        def record(s, c, loop=None):
            fc = model.failed_counts()
            rows["time_s"].append(c.time)
            rows["failed_tension"].append(fc["tension"])
            rows["failed_shear"].append(fc["shear"])
            d = model.displacements()[top].mean(axis=0)
            rows["top_displacement_m"].append(float(d[0] if self.shear else d[1]))
            prog.update(f"{self.name} t = {c.time:.3e} s  failed {fc['tension'] + fc['shear']}/{model.C}",
                        min(1.0, np.log10(1 + c.time) / np.log10(1 + o["t_max_s"])))

        record(solver, creep)
        res = run_to_failure(solver, creep, lambda s, c: model.failed_counts()["intact"] == 0, o["t_max_s"],
                             scheme=o["scheme"], relax_steps=3000, dt_min=o["dt_min_s"], dt_max=o["dt_max_s"],
                             on_step=record)
        record(solver, creep)
        prog.done()
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, **asm.summary(),
                   "options": o, "stress_pa": o["stress_pa"], "law": law.law,
                   "law_parameters": {k: getattr(law, k) for k in law.__dataclass_fields__},
                   **res, "failed_contacts": model.failed_counts(), "wall_time_s": time.time() - t0}
        self.model, self.solver, self.creep, self.assembly, self.curves = model, solver, creep, asm, rows
        if out is not None:
            self.write(out, summary, rows)
        return summary


class ShearLifetime(TensionLifetime):
    name = "shear-lifetime"
    description = "two blocks joined by one contact line under constant shear stress: lifetime (Fig. 4.6b)"
    options = {**TensionLifetime.options, "law": Option("single-contact-shear", "subcritical parameter set")}
    shear = True
