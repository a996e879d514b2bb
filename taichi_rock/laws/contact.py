"""Contact law: Mohr-Coulomb with tension cut-off and sudden softening to residual (Eq. 3.1-3.2).

Tension positive. States: INTACT, TENSION (failed in tension), SHEAR (failed in shear).
* normal: sigma_n = kn u_n; an intact contact fails in tension when sigma_n >= J_T and from
  then on carries at most the residual tensile strength J_rT (compression unlimited);
* shear (incremental): tau = tau_old + ks du_s, capped at tau_max = c - sigma_n tan(phi);
  an intact contact reaching tau_max fails in shear and drops to c_r, tan(phi_r), J_rT;
* any failed contact uses residual strengths: in compression it still carries normal force
  and residual friction.
"""
import taichi as ti

INTACT, TENSION, SHEAR = 0, 1, 2


@ti.func
def mohr_coulomb_softening(state: ti.i32, sn_trial, tau_trial, jt, c, tanphi, jt_r, c_r, tanphi_r):
    """Return (new_state, sigma_n, tau) for trial stresses; pure function of its arguments."""
    new_state = state
    sn = sn_trial
    if new_state == INTACT and sn >= jt:
        new_state = TENSION
    cur_jt, cur_c, cur_tp = jt, c, tanphi
    if new_state != INTACT:
        cur_jt, cur_c, cur_tp = jt_r, c_r, tanphi_r
    if sn > cur_jt:
        sn = cur_jt
    tau_max = ti.max(cur_c - sn * cur_tp, 0.0)
    tau = tau_trial
    if new_state == INTACT and ti.abs(tau) >= tau_max:
        new_state = SHEAR
        cur_jt, cur_c, cur_tp = jt_r, c_r, tanphi_r
        if sn > cur_jt:
            sn = cur_jt
        tau_max = ti.max(cur_c - sn * cur_tp, 0.0)
    if ti.abs(tau) > tau_max:
        tau = tau_max if tau > 0 else -tau_max
    return new_state, sn, tau


@ti.func
def friction_factor(sn, inv_halving_stress):
    """Factor on tan(phi) of normal-stress-dependent friction (asperity degradation):
    1 / (1 + max(-sigma_n, 0) / sigma_h), sigma_h the compressive normal stress that halves
    tan(phi); ``inv_halving_stress`` = 1 / sigma_h in 1/Pa, 0 for constant friction.
    The shear strength c + sigma tan(phi) / (1 + sigma / sigma_h) then bends from the slope
    tan(phi) at low stress towards the cap c + sigma_h tan(phi) at high stress."""
    fac = 1.0
    if inv_halving_stress > 0.0:
        fac = 1.0 / (1.0 + ti.max(-sn, 0.0) * inv_halving_stress)
    return fac


@ti.func
def stored_energy(sn, tau, kn, ks, length):
    """Elastic energy of a sub-contact (J/m): (sigma_n^2/kn + tau^2/ks) L / 2."""
    return 0.5 * (sn * sn / kn + tau * tau / ks) * length
