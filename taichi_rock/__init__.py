"""taichi-rock: grain-based discrete element simulation of brittle rock damage.

Conventions (stated once, used everywhere inside the package)
------------------------------------------------------------
* Units: SI throughout (m, Pa, N, kg, s). MPa, mm and GPa appear only at the edges
  (CLI arguments, printed reports). Two-dimensional quantities are per metre of
  thickness: a force is N/m, a platen load is N/m, an energy is J/m.
* Stress sign: **tension positive** (solid-mechanics convention). A uniaxial
  compression test therefore has a negative axial stress inside the solver;
  reported strengths (``peak_stress_pa``, ``tensile_strength_pa``) are positive
  magnitudes. The thesis writes contact normal stress tension positive too
  (Eq. 3.1), so contact laws match it directly; its compressive stresses
  (sigma_1, sigma_3 of triaxial tests) are magnitudes and are converted at the edges.
* Strain sign: extension positive; ``axial_strain`` reported positive in
  compression tests (shortening), as lab reports do.
* Contact orientation: a sub-contact joins node ``a`` of grain A to node ``b`` of
  grain B. Its unit normal ``n`` points from A to B (outward from A); its tangent
  ``t`` follows A's counter-clockwise boundary, ``n = (t_y, -t_x)``. The normal
  displacement ``u_n = (x_b - x_a) . n`` is positive when the contact opens.
  Shear displacement is incremental along ``t``.
* Contact stiffnesses are in Pa/m (stress per displacement); a sub-contact force is
  stress x tributary length (N/m).
* Random numbers: every random choice takes an explicit seed and draws from one
  ``numpy.random.Generator`` that is passed down; nothing uses global state.
"""

__version__ = "0.1.0"
# Bumped whenever the same inputs (rock, seed, resolution, options) give different numbers, so that
# caches of earlier results are not reused: 2 = grains in Hilbert order and the elastic predictor
# of the platen tests (session 4); 3 = IEEE-strict floating point, no fast math (session 25,
# taichi_rock.runtime).
RESULTS_VERSION = 3
