"""Sim-to-real gap diagnosis (``taichi-rock gap``): where simulation and lab disagree, which
unmodelled physical effect causes it, and how far the gap shrinks once it is added, checked
on rows withheld from calibration.

Modules: ``effects`` (candidate mechanisms, switchable in the solver), ``data`` (lab rows,
selectors, the calibration / withheld split), ``simulators`` (the DEM through Dask, and an
analytic stand-in with the same interface for fast tests), ``emulator`` + ``diagnose``
(the statistics), ``synth`` (twin experiments), ``report``.
"""
