"""Scenario classes: one per lab test family. Each builds a specimen and its loading,
drives the solver and writes summary.json + curves.csv; none defines kernels."""
from .arch import Arch
from .compression import TriaxialCompression, UniaxialCompression
from .creep import CreepCSTBD, CreepUCS
from .disc import CSTBD, Brazilian
from .edge_crack import EdgeCrack
from .fracture_pattern import FracturePattern
from .lifetime import ShearLifetime, TensionLifetime
from .tunnel import Tunnel

SCENARIOS = {cls.name: cls for cls in (UniaxialCompression, TriaxialCompression, Brazilian, CSTBD, TensionLifetime,
                                       ShearLifetime, CreepUCS, CreepCSTBD, FracturePattern, EdgeCrack, Tunnel, Arch)}


def get(name: str):
    from taichi_rock.params import ParameterError
    if name not in SCENARIOS:
        raise ParameterError(f"unknown scenario {name!r}; valid: {', '.join(sorted(SCENARIOS))}")
    return SCENARIOS[name]
