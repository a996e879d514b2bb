"""Post-processing and fits of lab or simulated results (NumPy/SciPy only; no Taichi, no plotting)."""
from .criteria import fit_energy_criterion, fit_hoek_brown

__all__ = ["fit_energy_criterion", "fit_hoek_brown"]

# damage indices, energy densities and crack thresholds (Sections 2.2, 3.4.1.2, 3.5)
from . import damage, energy, irrecoverable, thresholds  # noqa: E402
from .damage import (acoustic_emission_damage_index, contact_damage_index,  # noqa: E402
                     dissipation_damage_index, modulus_damage_index, tangent_modulus)
from .energy import (compare_with_solver, elastic_energy_density, energy_densities, fit_eq_3_17,  # noqa: E402
                     fit_eq_3_18, outer_work_density)
from .irrecoverable import unloading_budget  # noqa: E402
from .thresholds import (crack_damage_from_damage_index, crack_initiation_from_failures,  # noqa: E402
                         crack_initiation_from_lateral_strain, volumetric_reversal)

__all__ += [
    "damage", "energy", "irrecoverable", "thresholds", "unloading_budget",
    "acoustic_emission_damage_index", "contact_damage_index", "dissipation_damage_index", "modulus_damage_index",
    "tangent_modulus", "compare_with_solver", "elastic_energy_density", "energy_densities", "fit_eq_3_17",
    "fit_eq_3_18", "outer_work_density", "crack_damage_from_damage_index", "crack_initiation_from_failures",
    "crack_initiation_from_lateral_strain", "volumetric_reversal",
]
