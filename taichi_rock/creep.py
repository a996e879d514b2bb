"""Time-dependent damage: subcritical crack growth at the contacts, alternating with
mechanical relaxation under the (constant) applied load.

The creep kernels change only the contacts' current strengths (``jt``, ``coh`` of the
model); the mechanical contact law then detects a failure when the stress reaches the
degraded strength, so every failure goes through one code path. Time is physical (s) here;
the mechanical relaxation in between is the mass-scaled quasi-static solve.

Time-step schemes
-----------------
* ``error-controlled`` (default): the step goes exactly to the next predicted contact
  failure under frozen stress. Between failures the stresses do not change under a constant
  load (crack growth changes strength, not stiffness), so this is exact up to quadrature:
  Charles: the failure length is found by bisection and the time to reach it by Simpson's
  rule on ln a; every other crack is advanced by adaptive RK4 in ln a with steps of at most
  ``tolerance`` in ln a. Hillig-Charles: the strength rates are constant under frozen
  stress, so the time to failure is exact.
* ``thesis`` (Eq. 4.17): the step doubles after each creep step whose mechanical
  relaxation converged within ``quick_steps``, and drops to ``dt_min`` otherwise, capped at
  ``dt_max``.

Hillig-Charles in shear (Eq. 4.9): J_C falls at beta_1s exp(beta_2s |tau|) with no floor at
zero, so the shear strength J_C + |sigma| tan(phi) of a compressed contact keeps falling until it
meets |tau|, and every sheared contact has a finite time to failure, which the step control
schedules (``theory.hillig_charles_shear_lifetime``). Eq. 4.9 sets no floor, and with one at
J_C = 0 friction would hold every contact with |tau| < |sigma| tan(phi) for ever and the creep
would stall once no other contact is left to fail: measured in session 38 (coarse, seed 0,
HC-1), the tunnel at k0 = 1 then stands for ever after 6 creep steps, and the uniaxial creep
test at load ratio 0.84 fails within 1e10 s no more (without the floor: 2.6e9 s), where the
thesis has both fail (Sec. 5.3.2, Fig. 4.34).
Until session 38 the step control used the floor (such contacts were out of reach) while the
failure test did not, so these contacts failed at the time of the next other failure, too
late, and never once no reachable contact was left.
"""

import math
from dataclasses import dataclass

import numpy as np
import taichi as ti

from .laws.contact import INTACT, SHEAR, TENSION, friction_factor
from .laws.subcritical import charles_failure_length, charles_margin, charles_velocity, hillig_charles_rates
from .params import ParameterError, _check_range


@dataclass(frozen=True)
class CharlesParams:
    """Charles power law (Eq. 4.3-4.6). Velocities m/s, toughness Pa m^0.5; initial cracks
    a_i0 ~ U(0, C L_i) (``initial_crack_ratio_C``) or a fixed ``initial_crack_length_m``.

    ``K_crack_length_factor`` f sets the stress intensity of a contact's crack of length a,
    K = stress sqrt(pi f a): 1 (default; SPEC-NOTES' reconstruction, kept for every result up to
    session 22) or 0.5 (Eq. 4.6 as printed, sqrt(pi a_i / 2): a crack of length a_i through the
    middle of the contact, whose half-length a_i / 2 enters Tada et al.'s formula). Since K only
    appears as K / K_c, f = 0.5 is the same as both toughnesses times sqrt(2).

    ``mixed_mode_inclination`` m: 0 (default) takes K_I and K_II from the contact's own normal
    and shear stresses; 1 is Eq. 4.6 as printed, Tada's crack inclined at beta to a uniaxial
    stress sigma_m = |F| / (L - a): for a contact in tension and shear both K are the default's
    times sin(beta) = F_n / |F| (``laws.subcritical``). Eq. 4.6 and Sec. 5.2.3 together, as
    printed, are f = 0.5 with m = 1."""
    A_I_m_per_s: float
    n_I: float
    A_II_m_per_s: float
    n_II: float
    K_Ic_pa_sqrt_m: float
    K_IIc_pa_sqrt_m: float
    initial_crack_ratio_C: float | None = None
    initial_crack_length_m: float | None = None
    K_crack_length_factor: float = 1.0
    mixed_mode_inclination: float = 0.0
    law = "charles"

    def __post_init__(self):
        for k in ("A_I_m_per_s", "A_II_m_per_s"):
            _check_range(k, getattr(self, k), 0, None, unit="m/s")
        for k in ("n_I", "n_II"):
            _check_range(k, getattr(self, k), 0, None, lo_open=True)
        for k in ("K_Ic_pa_sqrt_m", "K_IIc_pa_sqrt_m"):
            _check_range(k, getattr(self, k), 0, None, lo_open=True, unit="Pa m^0.5")
        _check_range("K_crack_length_factor", self.K_crack_length_factor, 0, 1, lo_open=True)
        if self.mixed_mode_inclination not in (0, 1):
            raise ParameterError(f"mixed_mode_inclination = {self.mixed_mode_inclination!r} is not valid; valid: "
                                 f"0 (K from the contact's normal and shear stresses) or 1 (Eq. 4.6 as printed)")
        if (self.initial_crack_ratio_C is None) == (self.initial_crack_length_m is None):
            raise ParameterError("give exactly one of initial_crack_ratio_C (a0 ~ U(0, C L)) and "
                                 "initial_crack_length_m")
        if self.initial_crack_ratio_C is not None:
            _check_range("initial_crack_ratio_C", self.initial_crack_ratio_C, 0, 1, lo_open=True, hi_open=True)
        else:
            _check_range("initial_crack_length_m", self.initial_crack_length_m, 0, None, lo_open=True, unit="m")


@dataclass(frozen=True)
class HilligCharlesParams:
    """Hillig-Charles exponential law (Eq. 4.8-4.9): beta_1 in Pa/s, beta_2 in 1/Pa."""
    beta_1t_pa_per_s: float
    beta_2t_per_pa: float
    beta_1s_pa_per_s: float
    beta_2s_per_pa: float
    law = "hillig-charles"

    def __post_init__(self):
        for k in ("beta_1t_pa_per_s", "beta_1s_pa_per_s"):
            _check_range(k, getattr(self, k), 0, None, unit="Pa/s")
        for k in ("beta_2t_per_pa", "beta_2s_per_pa"):
            _check_range(k, getattr(self, k), 0, None, unit="1/Pa")


def law_from_dict(d: dict):
    """Build the law parameters from a preset's [subcritical.NAME] table."""
    d = {k: v for k, v in d.items() if k not in ("provenance",)}
    law = d.pop("law", None)
    if law == "charles":
        return CharlesParams(**d)
    if law == "hillig-charles":
        return HilligCharlesParams(**d)
    raise ParameterError(f"subcritical law {law!r}; valid: 'charles', 'hillig-charles'")


def law_from_preset(rock, name: str, overrides: str = "", k_ic: float | None = None,
                    k_iic: float | None = None):
    """The law of the rock preset's ``[subcritical.NAME]`` set; ``overrides`` is a comma list
    ``param=value`` replacing its parameters (e.g. ``n_I=30,A_I_m_per_s=1e-8``); K_Ic, K_IIc
    fill a Charles set that states none."""
    sets = rock.subcritical
    if name not in sets:
        raise ParameterError(f"option law = {name!r}: rock {rock.name!r} has subcritical sets {sorted(sets)}")
    d = dict(sets[name])
    for item in [t.strip() for t in (overrides or "").split(",") if t.strip()]:
        if "=" not in item:
            raise ParameterError(f"law_overrides: {item!r} is not name=value")
        k, v = (x.strip() for x in item.split("=", 1))
        allowed = set(CharlesParams.__dataclass_fields__) | set(HilligCharlesParams.__dataclass_fields__)
        if k not in allowed:
            raise ParameterError(f"law_overrides: unknown parameter {k!r}; valid: {sorted(allowed)}")
        try:
            d[k] = float(v)
        except ValueError:
            raise ParameterError(f"law_overrides: {k} = {v!r} is not a number") from None
    if d.get("law") == "charles":
        if k_ic is not None:
            d.setdefault("K_Ic_pa_sqrt_m", k_ic)
        if k_iic is not None:
            d.setdefault("K_IIc_pa_sqrt_m", k_iic)
    return law_from_dict(d)


@ti.data_oriented
class Creep:
    """Degradation state of a model's contacts and the creep-step kernels.

    Fields (C sub-contacts): a, a0 crack length [m]; jt0, coh0 intact strengths [Pa];
    fail_time [s] (-1 while intact).
    """

    def __init__(self, model, law, seed: int = 0, tolerance: float = 0.02):
        self.m, self.law = model, law
        self.is_charles = isinstance(law, CharlesParams)
        _check_range("tolerance", tolerance, 0, 1, lo_open=True, hi_open=True)
        self.tolerance = float(tolerance)
        C = max(model.C, 1)
        self.a, self.a0, self.jt0, self.coh0, self.fail_time = (ti.field(float, shape=C) for _ in range(5))
        self.dt_out = ti.field(float, shape=())
        L = model.assembly.sc_length
        if self.is_charles:
            if law.initial_crack_length_m is not None:
                a0 = np.full(model.C, law.initial_crack_length_m)
                if np.any(a0 >= L):
                    raise ParameterError(f"initial_crack_length_m = {law.initial_crack_length_m:g} m must be "
                                         f"shorter than the shortest contact, {L.min():g} m")
            else:
                a0 = np.random.default_rng([seed, 4]).uniform(0.0, law.initial_crack_ratio_C * L)
            a0 = np.maximum(a0, 1e-12 * L)
        else:
            a0 = np.zeros(model.C)
        self.a0.from_numpy(a0)
        self.a.from_numpy(a0)
        self.jt0.from_numpy(model.jt.to_numpy()[: model.C])
        self.coh0.from_numpy(model.coh.to_numpy()[: model.C])
        self.fail_time.from_numpy(np.full(model.C, -1.0))
        self.time = 0.0

    # ---------------------------------------------------------------- Charles
    @ti.func
    def _v(self, c, a):
        m = self.m
        return charles_velocity(a, m.clen[c], m.sn[c], m.tau[c], self.law.A_I_m_per_s, self.law.n_I, self.law.K_Ic_pa_sqrt_m,
                                self.law.A_II_m_per_s, self.law.n_II, self.law.K_IIc_pa_sqrt_m,
                                self.law.K_crack_length_factor, self.law.mixed_mode_inclination)

    @ti.func
    def _time_to(self, c, a, af):
        """Time (s) for the crack of contact c to grow from a to af under frozen stress:
        composite Simpson on u = ln a of a / v(a) (the integrand is smooth in u)."""
        n = 200
        u0, u1 = ti.log(a), ti.log(af)
        h = (u1 - u0) / n
        acc = 0.0
        for k in range(n + 1):
            u = u0 + k * h
            x = ti.exp(u)
            w = 2.0 + 2.0 * (k % 2)
            if k == 0 or k == n:
                w = 1.0
            acc += w * x / self._v(c, x)
        return acc * h / 3.0

    @ti.func
    def _tanphi(self, c):
        """tan(phi) of contact c at its present normal stress (the rock's normal-stress-dependent
        friction, if any, as in the mechanical step)."""
        m = self.m
        return m.tanphi[c] * friction_factor(m.sn[c], m.fric_soft[None])

    @ti.kernel
    def _charles_dt(self) -> float:
        m = self.m
        dt = math.inf
        ti.loop_config(serialize=True)  # deterministic reduction
        for c in range(m.C):
            if m.state[c] == INTACT:
                a = self.a[c]
                v = self._v(c, a)
                if v > 0:
                    af = charles_failure_length(a, m.clen[c], self.a0[c], m.sn[c], m.tau[c], self.jt0[c],
                                                self.coh0[c], self._tanphi(c), self.law.K_Ic_pa_sqrt_m,
                                                self.law.K_IIc_pa_sqrt_m, self.law.K_crack_length_factor,
                                                self.law.mixed_mode_inclination)
                    t = 0.0
                    if af > a * (1 + 1e-12):
                        t = self._time_to(c, a, af)
                    dt = ti.min(dt, t)
        return dt

    @ti.kernel
    def _charles_advance(self, dt: float, tol: float, t_end: float):
        m = self.m
        for c in range(m.C):
            if m.state[c] == INTACT:
                a = self.a[c]
                L = m.clen[c]
                t_left = dt
                it = 0
                while t_left > 0 and a < L and it < 100000:  # adaptive RK4 in u = ln a, du <= tol
                    it += 1
                    u = ti.log(a)
                    f1 = self._v(c, a) / a
                    h = t_left
                    if f1 > 0:
                        h = ti.min(t_left, tol / f1)
                    f2 = self._v(c, ti.min(ti.exp(u + 0.5 * h * f1), L)) / ti.exp(u + 0.5 * h * f1)
                    f3 = self._v(c, ti.min(ti.exp(u + 0.5 * h * f2), L)) / ti.exp(u + 0.5 * h * f2)
                    f4 = self._v(c, ti.min(ti.exp(u + h * f3), L)) / ti.exp(u + h * f3)
                    a = ti.min(ti.exp(u + h * (f1 + 2 * f2 + 2 * f3 + f4) / 6.0), L)
                    t_left -= h
                self.a[c] = a
                keep = (L - a) / (L - self.a0[c])
                m.jt[c] = self.jt0[c] * keep
                m.coh[c] = self.coh0[c] * keep
                r = charles_margin(a, L, self.a0[c], m.sn[c], m.tau[c], self.jt0[c], self.coh0[c], self._tanphi(c),
                                   self.law.K_Ic_pa_sqrt_m, self.law.K_IIc_pa_sqrt_m, self.law.K_crack_length_factor,
                                   self.law.mixed_mode_inclination)
                if r >= 1.0 - 1e-6:  # toughness or strength criterion met (Eq. 4.7): the contact fails
                    self._fail(c, TENSION if m.sn[c] > 0 else SHEAR, t_end)

    # ---------------------------------------------------------------- Hillig-Charles
    @ti.kernel
    def _hc_dt(self) -> float:
        m = self.m
        dt = math.inf
        ti.loop_config(serialize=True)
        for c in range(m.C):
            if m.state[c] == INTACT:
                rt, rs = hillig_charles_rates(m.sn[c], m.tau[c], self.law.beta_1t_pa_per_s, self.law.beta_2t_per_pa,
                                              self.law.beta_1s_pa_per_s, self.law.beta_2s_per_pa)
                if rt < 0 and m.sn[c] > 0:  # J_T falls to a tensile stress (never to a compressive one)
                    dt = ti.min(dt, ti.max(m.jt[c] - m.sn[c], 0.0) / -rt)
                if rs < 0:  # J_C has no floor: every sheared contact's strength J_C + |sigma| tan(phi) falls
                    cap = m.coh[c] - m.sn[c] * self._tanphi(c)
                    dt = ti.min(dt, ti.max(cap - ti.abs(m.tau[c]), 0.0) / (-rs))
        return dt

    @ti.kernel
    def _hc_advance(self, dt: float, t_end: float):
        m = self.m
        for c in range(m.C):
            if m.state[c] == INTACT:
                rt, rs = hillig_charles_rates(m.sn[c], m.tau[c], self.law.beta_1t_pa_per_s, self.law.beta_2t_per_pa,
                                              self.law.beta_1s_pa_per_s, self.law.beta_2s_per_pa)
                jt = m.jt[c] + rt * dt
                coh = m.coh[c] + rs * dt  # may fall below 0 (see the module docstring)
                s, tau = m.sn[c], ti.abs(m.tau[c])
                m.jt[c] = ti.max(jt, 0.0)
                m.coh[c] = coh
                if s > 0 and jt <= s * (1 + 1e-12):
                    self._fail(c, TENSION, t_end)  # strength reached (Eq. 4.9): fails in tension
                elif tau > 0 and tau >= (coh - s * self._tanphi(c)) * (1 - 1e-12):
                    self._fail(c, SHEAR, t_end)

    @ti.func
    def _fail(self, c, mode, t_end):
        """Fail contact c now: the next mechanical step carries it at residual strength.
        (Only lowering the strength to the stress would let a relaxing stress dip below it
        and the step to the 'next failure' shrink forever.)"""
        m = self.m
        m.state[c] = mode
        m.fail_step[c] = ti.cast(m.step_count[None], ti.i32)
        self.fail_time[c] = t_end

    # ---------------------------------------------------------------- public
    def next_step(self) -> float:
        """Error-controlled step (s): see the module docstring. inf when nothing grows."""
        return self._charles_dt() if self.is_charles else self._hc_dt()

    def advance(self, dt: float) -> None:
        """Grow cracks / degrade strengths over ``dt`` seconds under the current (frozen) stresses."""
        t_end = self.time + dt
        if self.is_charles:
            self._charles_advance(dt, self.tolerance, t_end)
        else:
            self._hc_advance(dt, t_end)
        self.time = t_end

    def crack_ratio(self) -> np.ndarray:
        return self.a.to_numpy()[: self.m.C] / self.m.assembly.sc_length

    def strength_ratio(self) -> np.ndarray:
        jt0 = self.jt0.to_numpy()[: self.m.C]
        return np.where(jt0 > 0, self.m.jt.to_numpy()[: self.m.C] / np.where(jt0 > 0, jt0, 1), 0.0)


def run_to_failure(solver, creep: Creep, failed, t_max: float, scheme: str = "error-controlled",
                   relax_ratio: float = 1e-6, relax_steps: int = 20000, dt_min: float = 1e-5, dt_max: float = 1e2,
                   quick_steps: int = 200, on_step=None, max_creep_steps: int = 100000, loop: dict | None = None) -> dict:
    """Alternate creep steps and mechanical relaxation until ``failed(solver, creep)`` says the
    specimen failed or ``t_max`` is reached (then the lifetime is a lower bound: censored).

    ``on_step(solver, creep, loop)`` is called after every creep step, at a consistent state:
    ``loop`` (JSON-able: creep step count, the Eq. 4.17 step, the mechanical step count at
    the start) together with the fields of solver, model and creep is everything needed to
    continue, so a checkpoint written there and passed back as ``loop`` resumes the run
    exactly. Returns {lifetime_s, censored, creep_steps, mechanical_steps}."""
    if scheme not in ("error-controlled", "thesis"):
        raise ParameterError(f"scheme = {scheme!r}; valid: 'error-controlled', 'thesis'")
    if loop is None:
        loop = {"n": 0, "dt_th": dt_min, "mech0": solver.steps}
        solver.relax(relax_ratio, relax_steps)
    else:
        loop = dict(loop)

    def result(censored):
        return {"lifetime_s": creep.time, "censored": censored, "creep_steps": loop["n"],
                "mechanical_steps": solver.steps - loop["mech0"]}

    while True:
        if failed(solver, creep):
            return result(False)
        if creep.time >= t_max or loop["n"] >= max_creep_steps:
            return result(True)
        dt = creep.next_step() if scheme == "error-controlled" else loop["dt_th"]
        if not math.isfinite(dt):  # nothing grows: infinite lifetime under this load
            creep.time = t_max
            continue
        dt = min(max(dt, 0.0), t_max - creep.time)
        creep.advance(dt)
        loop["n"] += 1
        used = solver.relax(relax_ratio, relax_steps)
        if scheme == "thesis":
            loop["dt_th"] = min(2.0 * loop["dt_th"], dt_max) if used <= quick_steps else dt_min
        if on_step:
            on_step(solver, creep, loop)
