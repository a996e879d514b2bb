"""Parameter dataclasses: minerals, contacts, rocks, solver settings.

Every dataclass is frozen and validated on construction; a bad value raises
:class:`ParameterError` naming the parameter, the value and its valid range.
All values are SI (see the package docstring for conventions).
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, fields, replace
from typing import Optional


class ParameterError(ValueError):
    """A user-facing parameter is outside its valid range."""


def _check_range(name: str, value, lo=None, hi=None, lo_open=False, hi_open=False, unit=""):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    bad = (lo is not None and (v < lo or (lo_open and v == lo))) or (
        hi is not None and (v > hi or (hi_open and v == hi)))
    if bad:
        left = "(" if lo_open or lo is None else "["
        right = ")" if hi_open or hi is None else "]"  # an infinite end is always open
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        u = f" {unit}" if unit else ""
        raise ParameterError(f"{name} = {value!r}{u} is outside its valid range {left}{lo_s}, {hi_s}{right}{u}")
    return v


@dataclass(frozen=True)
class ContactParams:
    """Elasto-plastic contact: Mohr-Coulomb with tension cut-off and softening (Eq. 3.1-3.2).

    Stresses in Pa (tension positive), stiffnesses in Pa/m, angles in degrees.
    """
    normal_stiffness_pa_per_m: float
    shear_stiffness_pa_per_m: float
    tensile_strength_pa: float
    cohesion_pa: float
    friction_angle_deg: float
    residual_tensile_strength_pa: float = 0.0
    residual_cohesion_pa: float = 0.0
    residual_friction_angle_deg: Optional[float] = None  # default: same as peak

    def __post_init__(self):
        _check_range("normal_stiffness_pa_per_m", self.normal_stiffness_pa_per_m, 0, None, lo_open=True, unit="Pa/m")
        _check_range("shear_stiffness_pa_per_m", self.shear_stiffness_pa_per_m, 0, None, lo_open=True, unit="Pa/m")
        _check_range("tensile_strength_pa", self.tensile_strength_pa, 0, None, unit="Pa")
        _check_range("cohesion_pa", self.cohesion_pa, 0, None, unit="Pa")
        _check_range("friction_angle_deg", self.friction_angle_deg, 0, 90, hi_open=True, unit="deg")
        if self.residual_friction_angle_deg is None:
            object.__setattr__(self, "residual_friction_angle_deg", float(self.friction_angle_deg))
        _check_range("residual_tensile_strength_pa", self.residual_tensile_strength_pa, 0, self.tensile_strength_pa,
                     unit="Pa (residual <= peak tensile_strength_pa)")
        _check_range("residual_cohesion_pa", self.residual_cohesion_pa, 0, self.cohesion_pa,
                     unit="Pa (residual <= peak cohesion_pa)")
        _check_range("residual_friction_angle_deg", self.residual_friction_angle_deg, 0, self.friction_angle_deg,
                     unit="deg (residual <= peak friction_angle_deg)")

    @staticmethod
    def mean(a: "ContactParams", b: "ContactParams") -> "ContactParams":
        """Contact between two minerals: arithmetic mean of both contact sets (thesis 3.3.1)."""
        kw = {f.name: 0.5 * (getattr(a, f.name) + getattr(b, f.name)) for f in fields(ContactParams)}
        return ContactParams(**kw)


@dataclass(frozen=True)
class Mineral:
    """A mineral: grain elasticity (plane strain, from K and G) and its intra-mineral contact set."""
    name: str
    density_kg_m3: float
    bulk_modulus_pa: float
    shear_modulus_pa: float
    contact: ContactParams
    volume_fraction: float = 1.0

    def __post_init__(self):
        if not self.name:
            raise ParameterError("mineral name must be a non-empty string")
        _check_range(f"{self.name}.density_kg_m3", self.density_kg_m3, 0, None, lo_open=True, unit="kg/m3")
        _check_range(f"{self.name}.bulk_modulus_pa", self.bulk_modulus_pa, 0, None, lo_open=True, unit="Pa")
        _check_range(f"{self.name}.shear_modulus_pa", self.shear_modulus_pa, 0, None, lo_open=True, unit="Pa")
        _check_range(f"{self.name}.volume_fraction", self.volume_fraction, 0, 1, lo_open=True)
        nu = self.poisson_ratio
        _check_range(f"{self.name}.poisson_ratio (from K and G)", nu, -1, 0.5, lo_open=True, hi_open=True)

    @staticmethod
    def from_young(name, density_kg_m3, youngs_modulus_pa, poisson_ratio, contact, volume_fraction=1.0):
        _check_range(f"{name}.youngs_modulus_pa", youngs_modulus_pa, 0, None, lo_open=True, unit="Pa")
        _check_range(f"{name}.poisson_ratio", poisson_ratio, -1, 0.5, lo_open=True, hi_open=True)
        e, nu = float(youngs_modulus_pa), float(poisson_ratio)
        return Mineral(name, density_kg_m3, e / (3 * (1 - 2 * nu)), e / (2 * (1 + nu)), contact, volume_fraction)

    @property
    def poisson_ratio(self) -> float:
        k, g = self.bulk_modulus_pa, self.shear_modulus_pa
        return (3 * k - 2 * g) / (2 * (3 * k + g))

    @property
    def youngs_modulus_pa(self) -> float:
        k, g = self.bulk_modulus_pa, self.shear_modulus_pa
        return 9 * k * g / (3 * k + g)

    @property
    def lame_lambda_pa(self) -> float:
        return self.bulk_modulus_pa - 2.0 * self.shear_modulus_pa / 3.0


@dataclass(frozen=True)
class IntraGranular:
    """Breakable grains (intra-granular fracture): each grain is cut along ``cuts`` straight chords
    between its own vertices into bonded sub-grains, joined by intra-granular contacts.

    The thesis's grains are unbreakable; this is an extension (``taichi_rock.gap`` effect
    ``breakable_grains``). An intra-granular contact of mineral M has M's contact set with the
    tensile strength and cohesion times ``strength_factor`` (residual strengths and friction
    unchanged) and both stiffnesses times ``stiffness_factor``: stiff, so that cutting the
    grains barely changes the elastic response (nodal masses are scaled with stiffness, so
    stiffer contacts do not shorten the step).
    """
    cuts: int = 1
    strength_factor: float = 2.0
    stiffness_factor: float = 10.0

    def __post_init__(self):
        if self.cuts not in (1, 2):
            raise ParameterError(f"intra_granular.cuts = {self.cuts!r} is outside its valid range {{1, 2}} "
                                 "(chords per grain: 2 or 3 sub-grains)")
        _check_range("intra_granular.strength_factor", self.strength_factor, 0, None, lo_open=True)
        _check_range("intra_granular.stiffness_factor", self.stiffness_factor, 1, None)

    def contact(self, grain_boundary: ContactParams) -> ContactParams:
        """The intra-granular contact set of a mineral whose grain-boundary set is given."""
        c, f, k = grain_boundary, float(self.strength_factor), float(self.stiffness_factor)
        return replace(c, normal_stiffness_pa_per_m=k * c.normal_stiffness_pa_per_m,
                       shear_stiffness_pa_per_m=k * c.shear_stiffness_pa_per_m,
                       tensile_strength_pa=f * c.tensile_strength_pa, cohesion_pa=f * c.cohesion_pa)


@dataclass(frozen=True)
class Rock:
    """A rock: its minerals (volume fractions sum to 1), resolution and provenance."""
    name: str
    minerals: tuple
    grain_edge_m: float = 0.002
    zone_edge_m: Optional[float] = None
    coarse_grain_edge_m: Optional[float] = None  # resolution 'coarse' (fan zones); None: 2 x grain_edge_m
    description: str = ""
    provenance: str = ""
    contact_pairs: tuple = ()  # ((name_a, name_b, ContactParams), ...) explicit overrides
    subcritical: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    intra_granular: Optional[IntraGranular] = None  # None: unbreakable grains (the thesis's model)
    # normal-stress-dependent contact friction (asperity degradation, not in the thesis's model):
    # tan(phi) / (1 + sigma_n / sigma_h) for a compressive sigma_n, on peak and residual friction;
    # sigma_h = friction_halving_stress_pa; None: constant friction
    friction_halving_stress_pa: Optional[float] = None

    def digest(self) -> str:
        """Short hash of every parameter (a changed preset file gives another digest); a rock
        with unbreakable grains and constant friction hashes as before ``intra_granular`` and
        ``friction_halving_stress_pa`` existed."""
        text = repr(self)
        for name in ("intra_granular", "friction_halving_stress_pa"):  # fields added later, off by default
            if getattr(self, name) is None:
                text = text.replace(f", {name}=None", "")
        return hashlib.sha1(text.encode()).hexdigest()[:12]

    @property
    def coarse_edge_m(self) -> float:
        """Grain edge of the quick-look resolution 'coarse' (fan zones)."""
        return 2.0 * self.grain_edge_m if self.coarse_grain_edge_m is None else self.coarse_grain_edge_m

    def __post_init__(self):
        if not self.minerals:
            raise ParameterError(f"rock {self.name!r} needs at least one mineral")
        _check_range("grain_edge_m", self.grain_edge_m, 0, None, lo_open=True, unit="m")
        if self.zone_edge_m is not None:
            _check_range("zone_edge_m", self.zone_edge_m, 0, self.grain_edge_m, lo_open=True,
                         unit="m (zone size must be > 0 and <= grain_edge_m)")
        if self.coarse_grain_edge_m is not None:
            _check_range("coarse_grain_edge_m", self.coarse_grain_edge_m, 0, None, lo_open=True, unit="m")
        total = sum(m.volume_fraction for m in self.minerals)
        if abs(total - 1.0) > 1e-6:
            raise ParameterError(f"mineral volume fractions of rock {self.name!r} sum to {total:g}; they must sum to 1")
        names = [m.name for m in self.minerals]
        if len(set(names)) != len(names):
            raise ParameterError(f"rock {self.name!r} has duplicate mineral names {names}")
        if self.friction_halving_stress_pa is not None:
            _check_range("friction_halving_stress_pa", self.friction_halving_stress_pa, 0, None, lo_open=True,
                         unit="Pa")  # leave it out for constant friction
        if self.intra_granular is not None and not isinstance(self.intra_granular, IntraGranular):
            raise ParameterError(f"rock {self.name!r}: intra_granular must be an IntraGranular, got "
                                 f"{type(self.intra_granular).__name__}")

    def mineral_index(self, name: str) -> int:
        for i, m in enumerate(self.minerals):
            if m.name == name:
                return i
        raise ParameterError(f"rock {self.name!r} has no mineral {name!r}; it has {[m.name for m in self.minerals]}")

    def contact_for(self, i: int, j: int) -> ContactParams:
        """Contact parameters between minerals i and j (explicit pair, else arithmetic mean)."""
        a, b = self.minerals[i], self.minerals[j]
        for na, nb, cp in self.contact_pairs:
            if {na, nb} == {a.name, b.name}:
                return cp
        if i == j:
            return a.contact
        return ContactParams.mean(a.contact, b.contact)

    def intra_contact_for(self, i: int) -> ContactParams:
        """Intra-granular contact set of mineral i (needs ``intra_granular``)."""
        if self.intra_granular is None:
            raise ParameterError(f"rock {self.name!r} has unbreakable grains (no intra_granular table)")
        return self.intra_granular.contact(self.contact_for(i, i))

    def with_contact(self, **changes) -> "Rock":
        """Copy with every mineral's contact set changed (e.g. stiff strong contacts for verification)."""
        ms = tuple(replace(m, contact=replace(m.contact, **changes)) for m in self.minerals)
        return replace(self, minerals=ms, contact_pairs=tuple(
            (a, b, replace(cp, **changes)) for a, b, cp in self.contact_pairs))


@dataclass(frozen=True)
class SolverSettings:
    """Explicit dynamic relaxation settings.

    local_damping: Cundall's non-viscous damping coefficient (0 = undamped, UDEC default 0.8).
    mass_scaling: scale nodal masses so every node has the same critical step (quasi-static
        runs; inertia is then fictitious and time is in steps). With False, real masses are
        used and the time step is ``safety`` times the critical step.
    safety: fraction of the critical time step (Gershgorin bound) used.
    steps_per_launch: steps fused in one kernel launch for the serial path.
    """
    local_damping: float = 0.8
    mass_scaling: bool = True
    safety: float = 0.8
    steps_per_launch: int = 200
    parallel: Optional[bool] = None  # None: chosen by model size
    gravity_m_s2: tuple = (0.0, 0.0)
    dt_override: Optional[float] = None  # force a time step (tests of the stability check)

    def __post_init__(self):
        _check_range("local_damping", self.local_damping, 0, 1, hi_open=True)
        _check_range("safety", self.safety, 0, 1, lo_open=True)
        if int(self.steps_per_launch) < 1:
            raise ParameterError(f"steps_per_launch = {self.steps_per_launch!r} is outside its valid range [1, inf)")
