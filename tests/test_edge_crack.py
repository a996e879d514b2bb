"""One-edged crack strip under constant tension (thesis Sec. 4.4): the DEM lifetime against the
exact quadrature of Eq. 4.10-4.16 (taichi_rock.theory.edge_crack_lifetime)."""
import numpy as np
import pytest

import scenarios
from scenarios.edge_crack import EdgeCrack, edge_crack_assembly
from taichi_rock import rocks, theory
from taichi_rock.params import ParameterError

W, H, S = 0.025, 0.05, 2e6
COCONINO = dict(A_I=1e-4, n_I=16.0, K_Ic=0.592e6)  # [subcritical.edge-crack] of coconino.toml


_RUNS = {}


def run(a0):
    """One run at 2 MPa with the default line (0.1 mm contacts, a_i0 = h/2), cached per module."""
    if a0 not in _RUNS:
        _RUNS[a0] = EdgeCrack(options={"a0_m": a0, "stress_pa": S}).run(progress=False)
    return _RUNS[a0]


def test_assembly_line_is_the_theory_segments():
    asm = edge_crack_assembly(rocks.load("coconino"), W, H, 0.0025, 1e-4)
    x = np.sort(asm.info["contact_x_m"])
    assert len(x) == 225 and np.allclose(asm.sc_length, 1e-4)
    assert np.allclose(x, 0.0025 + 1e-4 * (np.arange(225) + 0.5))  # contact i sits on theory segment i
    assert asm.zone_areas().min() > 0 and asm.zone_areas().sum() == pytest.approx(W * H, rel=1e-12)
    # the open crack faces are free boundary on both blocks, 0 <= x <= a0
    crack = asm.node_ref[asm.nodes_tagged("crack")]
    assert crack[:, 0].max() == pytest.approx(0.0025) and np.allclose(crack[:, 1], 0.5 * H)
    # contact side A is the bottom block and B the top one, so opening is tension (positive)
    assert np.all(asm.node_ref[asm.sc_prev, 0] > asm.node_ref[asm.sc_next, 0])
    assert np.all(asm.node_grain[asm.sc_a] == 0) and np.all(asm.node_grain[asm.sc_b] == 1)


def test_lifetime_matches_exact_theory():
    """Measured: sim/exact = 1.016 at a_m0 = 5.5 mm (and 0.97 at 4.5 mm). The tolerance, 10 %,
    is the spread measured when only the mesh grading changes (0.90-1.05 at 4.5 mm for
    mesh_growth 1.15-1.5); relaxation to 1e-5 instead of 1e-6 moves it by 0.3 %."""
    s = run(0.0055)
    exact = theory.edge_crack_lifetime(S, 0.0055, W, method="exact", **COCONINO)
    print(f"\nedge crack a0 = 5.5 mm, 2 MPa: DEM {s['lifetime_s']:.5g} s, exact {exact:.5g} s, "
          f"piecewise {s['theory_lifetime_s_piecewise']:.5g} s, ratio {s['lifetime_s'] / exact:.4f}, "
          f"creep steps {s['creep_steps']}, wall {s['wall_time_s']:.1f} s")
    assert not s["censored"] and not s["failed_on_loading"]
    assert s["theory_lifetime_s_exact"] == pytest.approx(exact, rel=1e-12)
    assert s["sim_over_theory"] == pytest.approx(s["lifetime_s"] / exact)
    assert s["lifetime_s"] == pytest.approx(exact, rel=0.10)
    # the crack grew one contact per creep step to where the tip contact's strength is reached
    # at once (DEM short-term toughness below K_Ic: 7.4 mm instead of a_cr = 8.48 mm), then ran
    assert 7.0e-3 < s["sim_last_stable_crack_length_m"] < s["theory_critical_crack_length_m"]
    assert s["failed_contacts"]["intact"] == 0


def test_longer_initial_crack_fails_sooner():
    t55, t65 = run(0.0055)["lifetime_s"], run(0.0065)["lifetime_s"]
    th55, th65 = (theory.edge_crack_lifetime(S, a, W, method="exact", **COCONINO) for a in (0.0055, 0.0065))
    print(f"\nlifetime ratio 5.5 mm / 6.5 mm: DEM {t55 / t65:.3f}, theory {th55 / th65:.3f}")
    assert t65 < t55
    # measured 14.8 against 12.2: the 6.5 mm run loses relatively more of its path to the early run-away
    assert t55 / t65 == pytest.approx(th55 / th65, rel=0.3)


@pytest.mark.parametrize("a0", [W, 0.03])
def test_crack_as_wide_as_the_specimen_is_refused(a0):
    with pytest.raises(ParameterError, match="a0_m"):
        scenarios.get("edge-crack")(options={"a0_m": a0, "width_m": W})


def test_bad_options_name_themselves():
    with pytest.raises(ParameterError, match="a0_m"):
        EdgeCrack(options={"a0_m": -1e-3})
    with pytest.raises(ParameterError, match="contact_length_m"):
        EdgeCrack(options={"a0_m": 0.024, "contact_length_m": 1e-3})
    with pytest.raises(ParameterError, match="law"):
        EdgeCrack(options={"law": "arch-9"}).law(1e-4)
