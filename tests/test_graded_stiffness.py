"""Graded tessellations: contact stiffness x rho / rho1 keeps the modulus of the calibrated grain edge.

With one kn (Pa/m) a grain assembly's compliance is 1 / E = 1 / E_grain + c rho / kn, rho the
grain-boundary length per unit area: grains r times smaller make the rock softer.
``geometry.graded_stiffness_scale`` multiplies kn, ks by rho / rho1 (rho1: a uniform tessellation
of edge d1), rho measured on the tessellation (``joint-density``) or taken as d1 / h(x) from the
grading asked for (``size-function``), so the modulus stays that of d1.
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


def test_size_function_scale_is_d1_over_the_grain_edge_asked_for():
    asm = assembly(0.002)
    n = asm.n_subcontacts

    def scale(h):
        return geometry.graded_stiffness_scale(asm, h, 0.002, "size-function")

    assert np.array_equal(scale(lambda x, y: np.full_like(x, 0.002)), np.ones(n))
    assert np.allclose(scale(lambda x, y: np.full_like(x, 0.0005)), 4.0)
    ramp = scale(lambda x, y: 0.001 + 0.1 * x)  # h = d1 at x = 1 cm
    xa = asm.node_ref[asm.sc_a, 0]
    assert np.allclose(ramp, np.maximum(0.002 / (0.001 + 0.1 * xa), 1.0))
    for measure in geometry.grading.MEASURES:
        with pytest.raises(ValueError, match="positive"):
            geometry.graded_stiffness_scale(asm, lambda x, y: np.zeros_like(x), 0.002, measure)
    with pytest.raises(ValueError, match="joint-density, size-function"):
        geometry.graded_stiffness_scale(asm, lambda x, y: np.full_like(x, 0.002), 0.002, "area")


def squares(nx, ny):
    """A tessellation of nx x ny unit squares (exact joint densities)."""
    from taichi_rock.geometry.topology import Tessellation
    V = np.array([(i, j) for j in range(ny + 1) for i in range(nx + 1)], float)
    def k(i, j):
        return j * (nx + 1) + i

    cells = [np.array([k(i, j), k(i + 1, j), k(i + 1, j + 1), k(i, j + 1)]) for j in range(ny) for i in range(nx)]
    return Tessellation(V, cells, np.zeros(len(V), int))


def test_joint_density_of_unit_squares_is_exact():
    # a strip of three: the ends share one edge (half of it theirs), the middle two
    assert np.allclose(geometry.grain_joint_density(squares(3, 1), smooth=False), [0.5, 1.0, 0.5])
    # smoothed over each cell and its neighbours: (0.5 + 1) / 2 at the ends, (0.5 + 1 + 0.5) / 3 in the middle
    assert np.allclose(geometry.grain_joint_density(squares(3, 1)), [0.75, 2 / 3, 0.75])
    assert np.allclose(geometry.grain_joint_density(squares(2, 2)), 1.0)
    # cells cut into sub-grains are measured as their grains: the chord between sub-grains is not a joint
    t = squares(2, 1)
    t.parent = np.array([0, 0])
    assert np.allclose(geometry.grain_joint_density(t, smooth=False), 0.0)
    t.parent = None
    assert np.allclose(geometry.grain_joint_density(t, smooth=False), 0.5)


def test_uniform_joint_density_is_that_of_irregular_hexagons():
    k = geometry.uniform_joint_density()
    assert 2 / np.sqrt(3) < k < 1.35  # regular hexagons of edge d1 give 1.155; measured 1.234


def test_measured_scale_follows_the_grains_that_were_made():
    """A uniform 2 mm tessellation told that it is 0.5 mm: the grading asked for would stiffen it 4 x,
    the measured density not at all; a real 0.5 mm tessellation is scaled by about d1 / h."""
    coarse = assembly(0.002)
    told = geometry.graded_stiffness_scale(coarse, lambda x, y: np.full_like(x, 0.0005), 0.002)
    fine = geometry.graded_stiffness_scale(assembly(0.0005), lambda x, y: np.full_like(x, 0.0005), 0.002)
    print(f"\nmeasured scale: 2 mm grains told 0.5 mm {told.mean():.2f}, 0.5 mm grains {fine.mean():.2f}")
    assert told.mean() < 1.15 and told.min() >= 1.0
    assert fine.mean() == pytest.approx(4.0, rel=0.12)
    assert np.array_equal(geometry.graded_stiffness_scale(coarse, lambda x, y: np.full_like(x, 0.002), 0.002),
                          np.ones(coarse.n_subcontacts))  # h = d1: exactly the calibrated stiffness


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
    e_scaled = {}
    for measure in geometry.grading.MEASURES:
        fine.sc_stiffness_scale = geometry.graded_stiffness_scale(fine, lambda x, y: np.full_like(x, 0.0005), 0.002,
                                                                  measure)
        e_scaled[measure] = modulus(fine)
    print(f"\nE: d = 2 mm {e_coarse / 1e9:.2f} GPa; d = 0.5 mm {e_fine / 1e9:.2f} GPa, with kn x 4 "
          f"{e_scaled['size-function'] / 1e9:.2f} GPa, with kn x rho / rho1 {e_scaled['joint-density'] / 1e9:.2f} GPa")
    assert e_fine / e_coarse < 0.7  # measured 0.53: the soft-contact effect the scale removes
    for e in e_scaled.values():
        assert e / e_coarse == pytest.approx(1.0, abs=0.08)  # measured 0.95 (kn x 4)
