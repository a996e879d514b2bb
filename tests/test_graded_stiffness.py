"""Graded tessellations: contact stiffness x d1 / h keeps the modulus of the calibrated grain edge.

With one kn (Pa/m) a grain assembly's compliance is 1 / E = 1 / E_grain + c / (kn d): grains r
times smaller make the rock softer. ``geometry.graded_stiffness_scale`` multiplies kn, ks by
d1 / h(x) (h: the tessellation's local grain edge) so the modulus stays that of d1.
"""
import numpy as np
import pytest

from taichi_rock import geometry
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.solver import Solver
from helpers import rock

L, S = 0.01, 10e6  # square specimen edge (m), vertical pressure (Pa)


def assembly(d, seed=0):
    return geometry.build(geometry.rectangle(L, L), rock(kn=5e13, ks=2.5e13, jt=1e12, c=1e12), seed=seed, d1=d,
                          d2=None)


def test_scale_is_d1_over_the_local_grain_edge():
    asm = assembly(0.002)
    n = asm.n_subcontacts
    assert np.array_equal(geometry.graded_stiffness_scale(asm, lambda x, y: np.full_like(x, 0.002), 0.002), np.ones(n))
    assert np.allclose(geometry.graded_stiffness_scale(asm, lambda x, y: np.full_like(x, 0.0005), 0.002), 4.0)
    ramp = geometry.graded_stiffness_scale(asm, lambda x, y: 0.001 + 0.1 * x, 0.002)  # h = d1 at x = 1 cm
    xa = asm.node_ref[asm.sc_a, 0]
    assert np.allclose(ramp, np.maximum(0.002 / (0.001 + 0.1 * xa), 1.0))
    with pytest.raises(ValueError, match="positive"):
        geometry.graded_stiffness_scale(asm, lambda x, y: np.zeros_like(x), 0.002)


def test_model_takes_the_scaled_stiffnesses():
    asm = assembly(0.002)
    asm.sc_stiffness_scale = np.linspace(1.0, 3.0, asm.n_subcontacts)
    m = Model(asm, Loading())
    assert np.allclose(m.kn.to_numpy(), 5e13 * asm.sc_stiffness_scale)
    assert np.allclose(m.ks.to_numpy(), 2.5e13 * asm.sc_stiffness_scale)


def modulus(asm):
    """Vertical secant modulus under pressure S on top and bottom (the sides free)."""
    xy = asm.node_ref
    bot, top = asm.nodes_tagged("bottom"), asm.nodes_tagged("top")
    fixed = {int(bot[np.argmin(np.abs(xy[bot, 0] - L / 2))]): 3, int(top[np.argmin(np.abs(xy[top, 0] - L / 2))]): 1}
    model = Model(asm, Loading(pressures={"top": S, "bottom": S}, fixed=fixed))
    solver = Solver(model)
    solver.relax(1e-6, 100000, chunk=500, watch_failures=False)
    assert solver.unbalanced_force_ratio() < 1e-5
    u = model.positions() - xy
    return -S / ((u[top, 1].mean() - u[bot, 1].mean()) / L)


def test_finer_grains_keep_the_modulus_only_with_scaled_contacts():
    e_coarse = modulus(assembly(0.002))
    fine = assembly(0.0005)
    e_fine = modulus(fine)
    fine.sc_stiffness_scale = geometry.graded_stiffness_scale(fine, lambda x, y: np.full_like(x, 0.0005), 0.002)
    e_scaled = modulus(fine)
    print(f"\nE: d = 2 mm {e_coarse / 1e9:.2f} GPa; d = 0.5 mm {e_fine / 1e9:.2f} GPa, with kn x 4 "
          f"{e_scaled / 1e9:.2f} GPa")
    assert e_fine / e_coarse < 0.7  # measured 0.53: the soft-contact effect the scale removes
    assert e_scaled / e_coarse == pytest.approx(1.0, abs=0.08)  # measured 0.95
