"""Breakable grains (intra-granular fracture): the cut tessellation, the intra-granular contacts,
the preset table, the gap effect, and what it does to an end-constrained UCS test."""
import dataclasses
import hashlib

import numpy as np
import pytest

from taichi_rock import geometry, rocks
from taichi_rock.gap import effects as fx
from taichi_rock.geometry.subgrains import split_cells
from taichi_rock.params import IntraGranular, ParameterError


def _edges(tess, parent=None):
    """Set of grain-boundary edges as vertex pairs (edges between different grains)."""
    inner, _ = tess.edges()
    if parent is not None:
        inner = inner[parent[inner[:, 2]] != parent[inner[:, 3]]]
    return {(min(u, v), max(u, v)) for u, v, *_ in inner}


@pytest.mark.parametrize("cuts", [1, 2])
def test_cuts_keep_every_grain_boundary_and_add_only_chords(cuts):
    spec = geometry.rectangle(0.0317, 0.0634)
    tess = geometry.tessellate(spec, 0.004, seed=3)
    sub = split_cells(tess, cuts, np.random.default_rng(0))
    assert sub.vertices is tess.vertices  # no vertex added: no T-junction on a neighbour's edge
    areas, parent_areas = sub.cell_areas(), tess.cell_areas()
    assert (areas > 0).all()
    assert np.allclose(np.bincount(sub.parent, weights=areas), parent_areas, rtol=1e-12)
    assert _edges(sub, sub.parent) == _edges(tess)
    pieces = np.bincount(sub.parent, minlength=len(tess.cells))
    n_vert = np.array([len(c) for c in tess.cells])
    assert np.all(pieces[n_vert == 3] == 1)  # a triangle has no chord
    assert np.all(pieces[n_vert >= 4] >= 2) and pieces.max() <= cuts + 1
    # every chord joins two vertices of its grain that are not neighbours along it
    inner, _ = sub.edges()
    chords = inner[sub.parent[inner[:, 2]] == sub.parent[inner[:, 3]]]
    for u, v, cl, _ in chords:
        loop = list(tess.cells[sub.parent[cl]])
        i, j = loop.index(u), loop.index(v)
        assert abs(i - j) not in (1, len(loop) - 1)


def test_assembly_of_breakable_grains():
    base = rocks.load("ldb")
    rk = dataclasses.replace(base, intra_granular=IntraGranular(cuts=1, strength_factor=2.0, stiffness_factor=10.0))
    spec = geometry.rectangle(0.0317, 0.0634)
    a0 = geometry.build(spec, base, seed=0, d1=0.004, d2=None)
    a1 = geometry.build(spec, rk, seed=0, d1=0.004, d2=None)
    # the same rock realisation: each sub-grain has its grain's mineral
    assert np.array_equal(a1.grain_mineral, a0.grain_mineral[a1.grain_parent])
    s0, s1 = a0.summary(), a1.summary()
    assert s1["n_grains"] == s0["n_grains"] and s1["n_subgrains"] > s0["n_grains"]
    assert s1["grain_edge_mean_m"] == s0["grain_edge_mean_m"]
    intra = a1.intra_subcontacts()
    assert s1["n_intra_subcontacts"] == intra.sum() > 0
    # grain-boundary sub-contacts are those of the unbroken model (same total length)
    assert a1.sc_length[~intra].sum() == pytest.approx(a0.sc_length.sum(), rel=1e-12)
    assert np.all(a1.grain_parent[a1.sc_grains[intra, 0]] == a1.grain_parent[a1.sc_grains[intra, 1]])
    assert np.all(a1.grain_parent[a1.sc_grains[~intra, 0]] != a1.grain_parent[a1.sc_grains[~intra, 1]])
    for t, (mi, mj) in enumerate(a1.type_minerals):
        cp = a1.type_params[t]
        if a1.type_intra[t]:
            gb = base.contact_for(mi, mi)
            assert mi == mj
            assert cp.tensile_strength_pa == pytest.approx(2.0 * gb.tensile_strength_pa)
            assert cp.cohesion_pa == pytest.approx(2.0 * gb.cohesion_pa)
            assert cp.normal_stiffness_pa_per_m == pytest.approx(10.0 * gb.normal_stiffness_pa_per_m)
            assert cp.residual_friction_angle_deg == gb.residual_friction_angle_deg
        else:
            assert cp == base.contact_for(mi, mj)
    assert a0.type_intra is not None and not a0.type_intra.any()


def test_assemble_cuts_a_given_tessellation_too():
    """Scenarios that tessellate themselves (tunnel, arch) call ``assemble``: it cuts the grains."""
    rk = dataclasses.replace(rocks.load("kirchberg"), intra_granular=IntraGranular())
    spec = geometry.rectangle(0.02, 0.02)
    tess = geometry.tessellate(spec, 0.004, seed=1)
    asm = geometry.assemble(spec, rk, tess, 1, None)
    assert asm.summary()["n_subgrains"] > len(tess.cells) == asm.summary()["n_grains"]
    assert tess.parent is None  # the caller's tessellation is left whole


def test_preset_table_and_digest(tmp_path):
    d, _ = rocks.load_dict("ldb")
    d["intra_granular"] = {"cuts": 2, "strength_factor": 1.5}
    p = tmp_path / "ldb-breakable.toml"
    p.write_text(rocks.dumps(d))
    r = rocks.load(p)
    assert r.intra_granular == IntraGranular(cuts=2, strength_factor=1.5, stiffness_factor=10.0)
    base = rocks.load("ldb")
    assert r.digest() != base.digest()
    # a rock with whole grains (and constant friction) hashes as it did before the fields existed
    text = repr(base).replace(", intra_granular=None", "").replace(", friction_halving_stress_pa=None", "")
    assert base.digest() == hashlib.sha1(text.encode()).hexdigest()[:12]
    with pytest.raises(ParameterError, match="has unbreakable grains"):
        base.intra_contact_for(0)


def test_gap_effect_cuts_the_grains_only_when_switched_on():
    base = rocks.load("kirchberg")
    assert fx.apply_rock(base, {}) is base
    r = fx.apply_rock(base, {"breakable_grains": 0.5})
    assert r.intra_granular.strength_factor == pytest.approx(2.0) and r.intra_granular.cuts == 1
    assert fx.values("breakable_grains", 0.0)["intra_strength_factor"] == float("inf")
    assert "breakable_grains" in fx.candidates()


def test_breakable_grains_unlock_an_end_constrained_ucs_test(tmp_path):
    """Coarse LdB (4 mm grains), 25 deg platen friction, seed 0. Measured: unbreakable 1055 MPa
    (cracks only along grain boundaries; columns of grains lock between the rough platens),
    breakable (intra-granular strength 2 x the boundary's) 312 MPa, with intra-granular cracks."""
    import scenarios
    opts = {"platen_friction_deg": 25.0}
    cls = scenarios.get("ucs")
    s0 = cls(rock="ldb", resolution="coarse", seed=0, options=opts).run(out=tmp_path / "whole", progress=False)
    s1 = cls(rock="ldb", resolution="coarse", seed=0, options=opts,
             effects={"breakable_grains": 0.5}).run(out=tmp_path / "breakable", progress=False)
    assert s1["peak_stress_pa"] < 0.5 * s0["peak_stress_pa"]
    fc = s1["failed_contacts"]
    assert fc["intra_tension"] + fc["intra_shear"] > 0
    assert "intra_tension" not in s0["failed_contacts"]
    # stiff intra-granular contacts: the elastic modulus moves by a few per cent only
    assert s1["youngs_modulus_pa"] == pytest.approx(s0["youngs_modulus_pa"], rel=0.1)
