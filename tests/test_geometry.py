"""Tessellation validity: exact coverage, shared edges, clean-up, notch, minerals, resolution."""
import numpy as np
import pytest

from taichi_rock import geometry
from taichi_rock.geometry.minerals import assign_minerals
from taichi_rock.params import ContactParams, Mineral, Rock
from helpers import rock


def _valid(asm, spec, rel=1e-9):
    areas = asm.tessellation.cell_areas()
    assert (areas > 0).all()
    assert abs(areas.sum() - spec.area) <= rel * spec.area
    assert (asm.zone_areas() > 0).all()
    assert abs(asm.zone_areas().sum() - spec.area) <= rel * spec.area
    inner, outer = asm.tessellation.edges()  # raises on T-junctions / edges shared by > 2 cells
    # sub-contact node pairs are coincident in the reference configuration
    d = np.linalg.norm(asm.node_ref[asm.sc_a] - asm.node_ref[asm.sc_b], axis=1)
    assert d.max() < 1e-12
    # tributary lengths add up to the total internal edge length
    li, _ = asm.tessellation.edge_lengths()
    assert asm.sc_length.sum() == pytest.approx(li.sum(), rel=1e-12)


@pytest.mark.parametrize("seed", [0, 1])
def test_rectangle_resolution_and_cleanup(seed):
    spec = geometry.rectangle(0.05, 0.1)
    asm = geometry.build(spec, rock(), seed=seed, d1=0.002, d2=0.0012)
    _valid(asm, spec)
    s = asm.summary()
    assert s["grain_edge_mean_m"] == pytest.approx(0.002, rel=0.05)
    assert s["grain_edge_min_m"] >= 0.2 * 0.002 * 0.999  # no sliver below the collapse length
    assert set(asm.tags) == {"left", "right", "top", "bottom"}


def test_disc_with_notch_has_no_contact_across_the_notch():
    spec = geometry.cut_notch(geometry.disc(0.05, 0.001), (0, 0), 0.015, 30.0, 0.0004)
    asm = geometry.build(spec, rock(), seed=4, d1=0.002, d2=None)
    _valid(asm, spec)
    assert "notch" in asm.tags
    th = np.radians(30.0)
    d = np.array([-np.sin(th), np.cos(th)])
    nrm = np.array([d[1], -d[0]])
    # grains on either side of the notch line, within its length, are never joined by a contact
    ca = asm.node_ref[asm.sc_a]
    ga, gb = asm.sc_grains[:, 0], asm.sc_grains[:, 1]
    cent = np.array([asm.node_ref[asm.node_grain == g].mean(0) for g in range(asm.n_grains)])
    sa, sb = cent[ga] @ nrm, cent[gb] @ nrm
    along = ca @ d
    crossing = (np.sign(sa) != np.sign(sb)) & (np.abs(along) < 0.0075 - 0.001) & (np.abs(ca @ nrm) < 0.0003)
    assert not crossing.any()
    notch_nodes = asm.nodes_tagged("notch")
    assert len(notch_nodes) > 10


def test_plate_with_hole_and_polygon():
    spec = geometry.plate_with_hole(0.05, 0.05, 0.0125, segment_m=0.001)
    asm = geometry.build(spec, rock(), seed=0, d1=0.002, d2=None)
    _valid(asm, spec)
    assert "hole" in asm.tags
    arch = np.array([[0, 0], [0.1, 0], [0.1, 0.03], [0.07, 0.03], [0.05, 0.015], [0.03, 0.03], [0, 0.03]])
    spec2 = geometry.polygon(arch)
    asm2 = geometry.build(spec2, rock(), seed=0, d1=0.003, d2=None)
    _valid(asm2, spec2)


def test_mineral_fractions_and_mean_contact_properties():
    c1 = ContactParams(1e13, 5e12, 4e6, 10e6, 30.0, 0.0, 0.0, 20.0)
    c2 = ContactParams(3e13, 1e13, 8e6, 20e6, 40.0, 0.0, 0.0, 30.0)
    r = Rock("two", (Mineral("a", 2600, 30e9, 20e9, c1, 0.3), Mineral("b", 2700, 50e9, 30e9, c2, 0.7)))
    spec = geometry.rectangle(0.05, 0.05)
    asm = geometry.build(spec, r, seed=9, d1=0.002, d2=None)
    areas = asm.tessellation.cell_areas()
    frac_a = areas[asm.grain_mineral == 0].sum() / areas.sum()
    assert frac_a == pytest.approx(0.3, abs=areas.max() / areas.sum())
    mixed = [k for k, (i, j) in enumerate(asm.type_minerals) if i != j][0]
    cp = asm.type_params[mixed]
    assert cp.tensile_strength_pa == pytest.approx(6e6)
    assert cp.normal_stiffness_pa_per_m == pytest.approx(2e13)
    assert cp.friction_angle_deg == pytest.approx(35.0)


def test_assign_minerals_seeded():
    a = np.ones(100)
    m1 = assign_minerals(a, [0.25, 0.75], np.random.default_rng(1))
    m2 = assign_minerals(a, [0.25, 0.75], np.random.default_rng(1))
    assert np.array_equal(m1, m2) and m1.sum() == 75


@pytest.mark.parametrize("name", ["kirchberg", "ldb"])
def test_granite_presets_reproduce_the_thesis_mean_contact_length(name):
    """Sec. 4.5.1 / 4.6.2.1: the mean contact length L_i of the thesis's LdB and Kirchberg II
    models is 0.3398 mm; the presets' derived grain and zone edges (1.08 / 0.65 mm) must give
    that mean tributary sub-contact length here (0.3394 mm measured on seeds 0, 1)."""
    from taichi_rock import rocks
    r = rocks.load(name)
    means = [geometry.build(geometry.rectangle(0.03, 0.03), r, seed=s).sc_length.mean() for s in (0, 1)]
    assert np.mean(means) == pytest.approx(0.3398e-3, rel=0.02)
    assert r.coarse_edge_m == 0.004  # 'coarse' kept at the quick-look 4 mm


def test_coarse_resolution_is_the_presets_or_twice_d1():
    import scenarios
    from dataclasses import replace
    base = rock()
    assert scenarios.get("ucs")(rock=base, resolution="coarse").grain_sizes() == (0.004, None)
    own = replace(base, coarse_grain_edge_m=0.005)
    assert scenarios.get("ucs")(rock=own, resolution="coarse").grain_sizes() == (0.005, None)
    assert scenarios.get("ucs")(rock=own, resolution="thesis").grain_sizes() == (0.002, None)
