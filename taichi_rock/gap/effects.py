"""Candidate unmodelled physical effects: switchable mechanisms in the solver.

Each effect has one *strength* s in [0, 1] (0 = off, the baseline model exactly) that maps
linearly onto its named physical parameters' documented ranges, a sentence on the physics,
and up to four hooks that a scenario calls while it builds a run:

* ``rock(rock, p)``: return a changed rock (e.g. breakable grains, which changes the geometry
  the scenario builds);
* ``options(scenario, opts, p)``: change scenario options (e.g. the platen friction angle);
* ``model(model, p, rng)``: change the built model's Taichi fields (contact strengths, zone
  moduli, initial apertures, the friction law) before any step is taken;
* ``law(law, p)``: change the subcritical crack-growth law (time-dependent tests).

An effect that has no hook for a test leaves that test unchanged: that is part of its
signature (``platen_friction`` does not touch a Brazilian disc). ``candidate=False`` marks
effects that ``gap synth`` may hide in synthetic data but that ``gap diagnose`` never
proposes (a control for "the true cause is not in the list").

The random choices of an effect (which contacts, which Weibull draws) come from a
generator seeded by the run's seed and the effect's name, so a run is reproducible.
"""
import dataclasses
import math
import zlib
from dataclasses import dataclass, field

import numpy as np

from ..params import ParameterError, _check_range

PLATEN_TESTS = ("ucs", "triaxial", "creep-ucs")


@dataclass(frozen=True)
class Parameter:
    name: str
    off: float  # value at strength 0
    full: float  # value at strength 1
    unit: str
    help: str

    def at(self, s: float) -> float:
        if self.name in _LOG_PARAMS:
            return self.off * (self.full / self.off) ** s
        if self.name in _INV_PARAMS:
            return math.inf if s == 0 else self.full / s
        return self.off + s * (self.full - self.off)


@dataclass(frozen=True)
class Effect:
    name: str
    description: str
    parameters: tuple
    candidate: bool = True
    options: object = None
    model: object = None
    law: object = None
    rock: object = None
    tests: tuple = field(default=())  # tests it acts on (documentation; () = all)

    def as_dict(self) -> dict:
        return {"name": self.name, "description": self.description, "candidate": self.candidate,
                "tests": list(self.tests) or "all",
                "parameters": [{"name": p.name, "off": _num(p.off), "at_strength_0.5": _num(p.at(0.5)),
                                "at_strength_1": _num(p.full), "unit": p.unit, "help": p.help}
                               for p in self.parameters]}


def _rng(model, name):
    seed = int(model.assembly.seed)
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


# ------------------------------------------------------------------ hooks
def _platen_friction(scenario, opts, p):
    if scenario in PLATEN_TESTS and "platen_friction_deg" in opts:
        opts["platen_friction_deg"] = p["platen_friction_deg"]
    return opts


def weibull_factors(n, cov, rng):
    """n draws of a Weibull variable with mean 1 and coefficient of variation ``cov``."""
    if cov <= 0:
        return np.ones(n)
    from scipy.optimize import brentq
    from scipy.special import gamma

    def cv(m):
        g1, g2 = gamma(1 + 1 / m), gamma(1 + 2 / m)
        return math.sqrt(g2 / g1 ** 2 - 1) - cov
    m = brentq(cv, 0.3, 200.0)
    return rng.weibull(m, n) / gamma(1 + 1 / m)


def _strength_heterogeneity(model, p, rng):
    cov = p["strength_cov"]
    if cov <= 0:
        return
    edge = model.assembly.sc_edge
    _, inv = np.unique(edge, return_inverse=True)
    w = weibull_factors(inv.max() + 1, cov, rng)[inv]  # one draw per grain edge
    jt, coh = model.jt.to_numpy() * w, model.coh.to_numpy() * w
    model.jt.from_numpy(jt)
    model.coh.from_numpy(coh)
    model.jt_r.from_numpy(np.minimum(model.jt_r.to_numpy(), jt))
    model.coh_r.from_numpy(np.minimum(model.coh_r.to_numpy(), coh))


def _friction_softening(model, p, rng):
    ref = p["friction_halving_stress_pa"]  # added to the rock's own softening, if it has one
    model.fric_soft[None] = model.fric_soft[None] + (0.0 if not math.isfinite(ref) else 1.0 / ref)


def _open_microcracks(model, p, rng):
    frac, closure = p["cracked_fraction"], p["closure_stress_pa"]
    if frac <= 0:
        return
    from ..laws.contact import TENSION
    edge = model.assembly.sc_edge
    edges = np.unique(edge)
    cracked = edges[rng.random(len(edges)) < frac]
    sel = np.isin(edge, cracked)
    kn = model.kn.to_numpy()
    gap = np.where(sel, closure / kn, 0.0)
    model.gap0.from_numpy(gap)
    model.un.from_numpy(gap)  # the opening the contact starts with
    state = model.state.to_numpy()
    state[sel] = TENSION  # an open crack has lost its bond: residual strengths
    model.state.from_numpy(state)


def _out_of_plane(model, p, rng):
    w = p["plane_stress_weight"]
    if w <= 0:
        return
    lam, mu = model.lam.to_numpy(), model.mu.to_numpy()
    lam_ps = 2 * lam * mu / (lam + 2 * mu)  # plane-stress lambda*
    model.lam.from_numpy((1 - w) * lam + w * lam_ps)


def _environment(law, p):
    f = p["velocity_factor"]
    if f == 1.0:
        return law
    if law.law == "charles":
        return dataclasses.replace(law, A_I_m_per_s=law.A_I_m_per_s * f, A_II_m_per_s=law.A_II_m_per_s * f)
    return dataclasses.replace(law, beta_1t_pa_per_s=law.beta_1t_pa_per_s * f,
                               beta_1s_pa_per_s=law.beta_1s_pa_per_s * f)


def _placebo(scenario, opts, p):
    return opts  # acts through the seed (see ``seed_offset``)


def _breakable_grains(rock, p):
    f = p["intra_strength_factor"]
    if not math.isfinite(f):
        return rock
    from ..params import IntraGranular
    return dataclasses.replace(rock, intra_granular=IntraGranular(cuts=1, strength_factor=f))


def _loading_rate(scenario, opts, p):
    if "axial_strain_per_step" in opts:
        opts["axial_strain_per_step"] = opts["axial_strain_per_step"] * p["rate_factor"]
        if p["rate_factor"] > 1:
            opts["equilibrium_ratio"] = 0.0  # continuous loading: no equilibrium between increments
    return opts


EFFECTS = {e.name: e for e in (
    Effect("platen_friction",
           "End friction between the steel platens and the specimen: confines the specimen ends, raises the "
           "compressive and triaxial peaks (the model's platens are frictionless by default).",
           (Parameter("platen_friction_deg", 0.0, 15.0, "deg", "platen-specimen friction angle"),),
           options=_platen_friction, tests=PLATEN_TESTS),
    Effect("strength_heterogeneity",
           "Contact strength heterogeneity: tensile strength and cohesion of each grain edge multiplied by a "
           "Weibull factor of mean 1 (flaws of different size), which lowers the tensile and toughness values "
           "more than the confined strengths.",
           (Parameter("strength_cov", 0.0, 0.6, "-", "coefficient of variation of the Weibull factor"),),
           model=_strength_heterogeneity),
    Effect("friction_softening",
           "Normal-stress dependence of contact friction (asperity degradation): tan(phi) / (1 + sigma_n / "
           "sigma_h) in compression, which bends the triaxial strength envelope downwards at high confinement.",
           (Parameter("friction_halving_stress_pa", math.inf, 300e6, "Pa",
                      "normal stress at which the friction coefficient has halved (inf = off; strength s "
                      "maps 1/sigma_h linearly: 1/sigma_h = s / 300 MPa)"),),
           model=_friction_softening),
    Effect("open_microcracks",
           "Pre-existing open microcracks on grain boundaries: a fraction of the contacts start unbonded with an "
           "aperture that closes at a normal stress, which lowers the modulus at low stress (initial "
           "nonlinearity) and the strength a little.",
           (Parameter("cracked_fraction", 0.0, 0.1, "-", "fraction of grain edges that are open cracks"),
            Parameter("closure_stress_pa", 0.0, 60e6, "Pa", "normal stress that closes a crack (aperture = "
                      "closure stress / kn)")),
           model=_open_microcracks),
    Effect("out_of_plane",
           "Out-of-plane constraint: the 2D model is plane strain; a real specimen's free faces are closer to "
           "plane stress. The zone Lame lambda is blended towards plane stress, lambda* = 2 lambda mu / "
           "(lambda + 2 mu), which lowers E and Poisson's ratio of the grains.",
           (Parameter("plane_stress_weight", 0.0, 1.0, "-", "0 plane strain, 1 plane stress"),),
           model=_out_of_plane),
    Effect("environment",
           "Environment in subcritical crack growth (humidity, temperature): the crack velocity of the Charles "
           "law (A_I, A_II) or the degradation rate of the Hillig-Charles law (beta_1t, beta_1s) multiplied by "
           "a factor (x1000 at strength 1), which shortens creep lifetimes and nothing else.",
           (Parameter("velocity_factor", 1.0, 1000.0, "-", "factor on the crack velocity; log10 of it is linear "
                      "in the strength (1 -> 10^(3 s))"),),
           law=_environment, tests=("creep-ucs", "creep-cstbd", "tension-lifetime", "shear-lifetime")),
    Effect("breakable_grains",
           "Intra-granular fracture: every grain is cut along one chord between two of its vertices into two "
           "sub-grains bonded by stiff intra-granular contacts (10 x the mineral's stiffness) whose tensile "
           "strength and cohesion are a factor times the grain boundary's; cracks can then run through grains, "
           "which caps the strength where grain-boundary cracks alone lock (confined and end-constrained "
           "specimens).",
           (Parameter("intra_strength_factor", math.inf, 1.0, "-",
                      "intra-granular / grain-boundary tensile strength and cohesion (inf = unbreakable; strength s "
                      "gives 1 / s: 2 at s = 0.5)"),),
           rock=_breakable_grains),
    Effect("placebo",
           "Control with no physical link to the observables: its parameter re-draws the grain realisation "
           "(a seed offset), so it can only fit noise. An effect that does not beat it explains nothing.",
           (Parameter("realisation", 0.0, 1e6, "-", "seed offset (rounded; far above the synthetic specimens' "
                      "1000 (1 + j) + seed, so the placebo never re-draws a specimen of the lab data)"),),
           options=_placebo),
    Effect("loading_rate",
           "Loading faster than quasi-static (not rate-converged): platen speed multiplied and no equilibrium "
           "between increments, which raises every peak. Not a candidate: hidden in synthetic data to check "
           "that a cause outside the list gives 'unexplained' or 'ambiguous'.",
           (Parameter("rate_factor", 1.0, 20.0, "-", "factor on the platen speed"),),
           candidate=False, options=_loading_rate, tests=("ucs", "triaxial", "brazilian", "cstbd")),
)}

# parameters whose log is linear in the strength (rates and factors spanning decades)
_LOG_PARAMS = {"velocity_factor"}
_INV_PARAMS = {"friction_halving_stress_pa", "intra_strength_factor"}


def values(name: str, s: float) -> dict:
    """Physical parameter values of effect ``name`` at strength ``s``."""
    return {p.name: p.at(s) for p in EFFECTS[name].parameters}


def resolve(effects) -> dict:
    """Validate ``{name: strength}`` (strength in [0, 1]); drops zero strengths."""
    out = {}
    for name, s in dict(effects or {}).items():
        if name not in EFFECTS:
            raise ParameterError(f"effect {name!r} unknown; valid: {', '.join(sorted(EFFECTS))}")
        s = _check_range(f"strength of effect {name}", s, 0, 1)
        if s > 0:
            out[name] = float(s)
    return out


def parse(text: str) -> dict:
    """``NAME=STRENGTH[,NAME=STRENGTH]`` or ``none``."""
    text = (text or "").strip()
    if text in ("", "none"):
        return {}
    out = {}
    for item in [t.strip() for t in text.split(",") if t.strip()]:
        if "=" not in item:
            raise ParameterError(f"--effect {item!r}: expected NAME=STRENGTH with STRENGTH in [0, 1], or 'none'")
        k, v = (x.strip() for x in item.split("=", 1))
        try:
            out[k] = float(v)
        except ValueError:
            raise ParameterError(f"--effect {k}: strength {v!r} is not a number in [0, 1]") from None
    return resolve(out)


def seed_offset(effects: dict) -> int:
    s = effects.get("placebo", 0.0)
    return int(round(values("placebo", s)["realisation"])) if s else 0


def apply_options(scenario: str, opts: dict, effects: dict) -> dict:
    opts = dict(opts)
    for name, s in effects.items():
        e = EFFECTS[name]
        if e.options is not None:
            opts = e.options(scenario, opts, values(name, s))
    return opts


def apply_rock(rock, effects: dict):
    for name, s in effects.items():
        e = EFFECTS[name]
        if e.rock is not None:
            rock = e.rock(rock, values(name, s))
    return rock


def apply_model(model, effects: dict) -> None:
    for name, s in effects.items():
        e = EFFECTS[name]
        if e.model is not None:
            e.model(model, values(name, s), _rng(model, name))


def apply_law(law, effects: dict):
    for name, s in effects.items():
        e = EFFECTS[name]
        if e.law is not None:
            law = e.law(law, values(name, s))
    return law


def acting_on(scenario: str, effects: dict) -> dict:
    """The effects that change a run of ``scenario`` (an effect whose ``tests`` exclude it
    leaves the run identical to the baseline, so the run can be shared with it)."""
    return {n: s for n, s in effects.items() if s and (not EFFECTS[n].tests or scenario in EFFECTS[n].tests)}


def candidates() -> list:
    return [n for n, e in EFFECTS.items() if e.candidate]


def describe() -> list:
    """Every effect as a JSON-ready dict (``gap effects --json``)."""
    return [EFFECTS[n].as_dict() for n in EFFECTS]


def _num(v):
    return "inf" if v == math.inf else v
