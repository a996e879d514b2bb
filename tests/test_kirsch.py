"""Kirsch: plate with a circular hole under far-field stress, stiff strong contacts.

Tangential stress at the hole wall (tension positive): sidewall -(3 - k0) s0, crown
-(3 k0 - 1) s0 for vertical compression s0 and horizontal k0 s0 (infinite plate). The
model's zone stresses in the first ring around the wall (centroids within 1 mm of it,
+-12 deg around the sidewall or crown) are compared with the Kirsch field evaluated at the
same centroids; their ratio times the Kirsch wall value is the model's wall stress.
The plate is 12 hole diameters wide so that the finite-plate correction stays below 1 %.
"""
import numpy as np
import pytest

from taichi_rock import geometry
from taichi_rock.analysis.kirsch import kirsch_polar
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.solver import Solver
from helpers import rock

W, D, S0 = 0.24, 0.02, 10e6
A = 0.5 * D
C = np.array([0.5 * W, 0.5 * W])


def kirsch_tangential(xy, k0):
    _, s_tt, _, r, th = kirsch_polar(xy - C, A, S0, k0)
    return s_tt, r, th


def wall_ratio(asm, sig, k0, theta_deg, band=1e-3, half_angle=12.0):
    zc = asm.node_ref[asm.zone_nodes].mean(axis=1)
    exact, r, th = kirsch_tangential(zc, k0)
    et = np.column_stack([-np.sin(th), np.cos(th)])
    s_tt = np.einsum("ni,nij,nj->n", et, sig, et)
    dth = (np.degrees(th) - theta_deg + 180) % 360 - 180
    sel = (np.abs(dth) < half_angle) & (r < A + band)
    return s_tt[sel].mean() / exact[sel].mean(), int(sel.sum())


def stiff_plate(width):
    """A square plate of ``width`` with the hole D at its centre, stiff unbreakable contacts, grains
    graded from 0.6 mm at the wall to 8 mm."""
    r = rock(kn=2e15, ks=1e15, jt=1e12, c=1e12, K=30e9, G=20e9)
    hmin, c = 0.0006, 0.5 * width
    spec = geometry.plate_with_hole(width, width, D, segment_m=0.5 * hmin)
    size = lambda x, y: np.minimum(hmin + 0.12 * np.maximum(np.hypot(x - c, y - c) - A, 0), 0.008)
    return geometry.build(spec, r, seed=2, d1=hmin, d2=None, size_function=size)


def centre_supports(asm, c):
    """The bottom-centre node held in x and y, the top-centre node in x (no load carried)."""
    xy = asm.node_ref
    bot, top = asm.nodes_tagged("bottom"), asm.nodes_tagged("top")
    return {int(bot[np.argmin(np.abs(xy[bot, 0] - c[0]))]): 3, int(top[np.argmin(np.abs(xy[top, 0] - c[0]))]): 1}


@pytest.fixture(scope="module")
def plate():
    return stiff_plate(W)


@pytest.mark.parametrize("k0", [0.0, 1.0])
def test_kirsch_wall_stress(plate, k0):
    asm = plate
    load = Loading(pressures={"top": S0, "bottom": S0, "left": k0 * S0, "right": k0 * S0},
                   fixed=centre_supports(asm, C))
    model = Model(asm, load)
    solver = Solver(model)
    solver.relax(1e-5, 80000, chunk=500, watch_failures=False)
    assert solver.unbalanced_force_ratio() < 1e-4
    sig = model.zone_stress()
    side, n_side = wall_ratio(asm, sig, k0, 0.0)
    crown, n_crown = wall_ratio(asm, sig, k0, 90.0)
    print(f"\nKirsch k0={k0}: {asm.n_grains} grains, {solver.steps} steps; sidewall model/Kirsch {side:.4f} "
          f"({n_side} zones) -> {side * (3 - k0) * S0 / 1e6:.2f} MPa vs {(3 - k0) * S0 / 1e6:.1f} MPa compression; "
          f"crown {crown:.4f} ({n_crown} zones)")
    assert side == pytest.approx(1.0, abs=0.05)
    assert crown == pytest.approx(1.0, abs=0.10)  # the crown (tension for k0 = 0) converges slower
    assert model.failed_counts()["intact"] == model.C


# ------------------------------------------------------------------ Kirsch's tractions on a finite plate
def test_kirsch_field_exact_properties():
    """taichi_rock.analysis.kirsch: free at the hole, the far field at infinity, the wall values,
    and in equilibrium (div sigma = 0 by central differences)."""
    from taichi_rock.analysis.kirsch import kirsch_stress
    a, s0 = 0.01, 60e6
    for k0 in (0.0, 0.25, 1.0):
        th = np.linspace(0.0, 2 * np.pi, 37)
        er = np.column_stack([np.cos(th), np.sin(th)])
        t = np.einsum("nij,nj->ni", kirsch_stress(a * er, a, s0, k0), er)
        assert np.abs(t).max() < 1e-6 * s0  # sigma . e_r = 0 at r = a
        far = kirsch_stress(1e4 * a * er, a, s0, k0)
        assert np.allclose(far, np.diag([-k0 * s0, -s0]), atol=1e-6 * s0)
        wall = kirsch_stress(a * np.array([[1.0, 0.0], [0.0, 1.0]]), a, s0, k0)
        assert wall[0, 1, 1] == pytest.approx(-(3 - k0) * s0)  # sidewall hoop = sigma_yy
        assert wall[1, 0, 0] == pytest.approx(-(3 * k0 - 1) * s0, abs=1e-6 * s0)  # crown hoop = sigma_xx
        rng = np.random.default_rng(0)
        p = rng.uniform(-4 * a, 4 * a, (50, 2))
        p = p[np.hypot(p[:, 0], p[:, 1]) > 1.3 * a]
        h = 1e-6 * a
        dx = (kirsch_stress(p + [h, 0], a, s0, k0) - kirsch_stress(p - [h, 0], a, s0, k0)) / (2 * h)
        dy = (kirsch_stress(p + [0, h], a, s0, k0) - kirsch_stress(p - [0, h], a, s0, k0)) / (2 * h)
        div = np.stack([dx[:, 0, 0] + dy[:, 0, 1], dx[:, 1, 0] + dy[:, 1, 1]], axis=1)
        assert np.abs(div).max() * a < 1e-5 * s0


def test_segment_loads_of_a_uniform_field_are_the_face_tractions():
    """A uniform stress on a rectangle: pressures sigma_yy / sigma_xx on the faces, the shear as
    fixed-direction traction (exact), nothing on faces not asked for."""
    from helpers import two_squares

    from taichi_rock.loading import segment_loads
    asm = two_squares(rock())
    sig = np.array([[-3e6, 1e6], [1e6, -5e6]])
    p, t = segment_loads(asm, lambda x: np.broadcast_to(sig, (len(x), 2, 2)), ("top", "bottom", "left"))
    for tag, pressure, traction in (("top", 5e6, (1e6, 0)), ("bottom", 5e6, (-1e6, 0)), ("left", 3e6, (0, -1e6)),
                                    ("right", 0.0, (0, 0))):
        on = asm.seg_tag == asm.tags.index(tag)
        assert on.any()
        assert np.allclose(p[on], pressure) and np.allclose(t[on], traction)


@pytest.mark.parametrize("k0", [0.0, 0.25])
def test_small_plate_with_kirsch_tractions_reads_kirsch(k0):
    """The thesis's W / D = 4 plate, loaded on its sides by the tractions of Kirsch's field
    (tunnel option boundary = kirsch), has Kirsch's field as its exact answer: the stiff model
    reads Kirsch at the wall within the wide plate's tolerances, where uniform pressures on the
    same plate give 1.19 / 1.48 (k0 = 0) and 1.17 / 2.32 (k0 = 0.25) x Kirsch (plate_hole). The
    crown at k0 = 0.25 is a tension of only 0.25 s0 (measured: 1.15 x Kirsch, an error of 0.04 s0),
    so its tolerance is 0.05 s0 there, 0.1 x Kirsch at k0 = 0 (measured 1.06)."""
    from taichi_rock.analysis.kirsch import kirsch_stress
    from taichi_rock.loading import segment_loads
    asm = stiff_plate(4 * D)
    c = np.array([2 * D, 2 * D])
    model = Model(asm, Loading(fixed=centre_supports(asm, c)))
    model.set_segment_loads(*segment_loads(asm, lambda x: kirsch_stress(x - c, A, S0, k0),
                                           ("top", "bottom", "left", "right")))
    solver = Solver(model)
    solver.relax(1e-5, 80000, chunk=500, watch_failures=False)
    assert solver.unbalanced_force_ratio() < 1e-4
    sig = model.zone_stress()
    rel = asm.node_ref[asm.zone_nodes].mean(axis=1) - c
    _, s_tt, _, rr, th = kirsch_polar(rel, A, S0, k0)
    et = np.column_stack([-np.sin(th), np.cos(th)])
    model_tt = np.einsum("ni,nij,nj->n", et, sig, et)
    out = {}
    for where, theta in (("sidewall", 0.0), ("crown", 90.0)):
        dth = (np.degrees(th) - theta + 90) % 180 - 90
        sel = (np.abs(dth) < 12.0) & (rr < A + 1e-3)
        ref = -(3 - k0) * S0 if where == "sidewall" else -(3 * k0 - 1) * S0
        out[where] = (ref + np.mean(model_tt[sel] - s_tt[sel])) / ref  # additive correction, as the tunnel
    print(f"\nW/D = 4 with Kirsch's tractions, k0 = {k0}: {asm.n_grains} grains, {solver.steps} steps; model / "
          f"Kirsch sidewall {out['sidewall']:.4f}, crown {out['crown']:.4f}")
    assert out["sidewall"] == pytest.approx(1.0, abs=0.05)
    assert abs(out["crown"] - 1.0) * abs(3 * k0 - 1) < (0.10 if k0 == 0 else 0.05)
