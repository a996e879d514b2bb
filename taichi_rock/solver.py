"""Explicit stepping: zone stresses, contact law, platens and pressures, damped update.

One step (central differences, Cundall's local non-viscous damping):

1. zones: co-rotational CST stress and corner forces (laws.elastic);
2. sub-contacts: normal and incremental shear displacement, Mohr-Coulomb with softening
   (laws.contact), force on both nodes;
3. platens: penalty normal force and frictional tangential force per node; totals;
4. loaded segments: pressure along the current normal;
5. nodes: gather forces through CSR indices (deterministic), damp, update v and x,
   accumulate external work and damping dissipation with the mid-step velocity, which
   makes the discrete work-kinetic energy theorem exact;
6. platens move (velocity control or servo to a target force).

Two launch strategies share the same ``@ti.func`` bodies: ``advance_serial`` runs many
steps inside one kernel as serial loops (small models: no launch or thread overhead);
``step_parallel`` runs one step as parallel top-level loops (large models).

The kernels live in :class:`StepKernels`, which reads a model's pooled fields
(``taichi_rock.storage``) and its live sizes from ``counts``: a process compiles them once per
storage, and every model that storage serves next runs them as they are. :class:`Solver` is
the model's driver (stepping, relaxation, health checks, energies, platen control).
"""

import math

import taichi as ti

from . import storage
from .laws.contact import INTACT, friction_factor, mohr_coulomb_softening, stored_energy
from .laws.elastic import biot_strain, hooke_plane_strain, out_of_plane_stress, polar_rotation
from .loading import SERVO
from .storage import CONTACTS, NODES, PLATEN_NODES, PLATENS, SEGMENTS, ZONES

PARALLEL_THRESHOLD_NODES = 60_000


class NumericalError(RuntimeError):
    """The explicit integration went unstable; the message names the step and the place."""


@ti.data_oriented
class StepKernels:
    """The step's ``@ti.func`` bodies and kernels over one storage ``m`` (its fields, live sizes
    in ``m.counts``, local damping in ``m.damping``); built once per storage."""

    def __init__(self, store):
        self.m = store
        for name in storage.SOLVER_FIELDS:  # the solver's state (nodal force sums, predictor, energies)
            setattr(self, name, getattr(store, name))

    # ------------------------------------------------------------ per-element physics
    @ti.func
    def zone_corner_forces(self, z):
        """Forces of zone z on its corners 1 and 2 (corner 0 gets -(f1 + f2)): co-rotational CST
        (laws.elastic) written out in scalars, the hot loop."""
        m = self.m
        n0, n1, n2 = m.zn[z][0], m.zn[z][1], m.zn[z][2]
        x0 = m.x[n0]
        e1 = m.x[n1] - x0
        e2 = m.x[n2] - x0
        B = m.Bm[z]
        F00 = e1[0] * B[0, 0] + e2[0] * B[1, 0]
        F01 = e1[0] * B[0, 1] + e2[0] * B[1, 1]
        F10 = e1[1] * B[0, 0] + e2[1] * B[1, 0]
        F11 = e1[1] * B[0, 1] + e2[1] * B[1, 1]
        aa, bb = F00 + F11, F10 - F01
        ir = 1.0 / ti.sqrt(aa * aa + bb * bb)
        c, sn = aa * ir, bb * ir  # polar rotation R = [[c, -s], [s, c]]
        U00 = c * F00 + sn * F10 - 1.0  # Biot strain U - I, U = R^T F
        U11 = -sn * F01 + c * F11 - 1.0
        U01 = 0.5 * ((c * F01 + sn * F11) + (-sn * F00 + c * F10))
        lam, mu = m.lam[z], m.mu[z]
        tr = lam * (U00 + U11)
        s00, s11, s01 = tr + 2.0 * mu * U00, tr + 2.0 * mu * U11, 2.0 * mu * U01
        P00, P01 = c * s00 - sn * s01, c * s01 - sn * s11  # first Piola stress P = R sigma
        P10, P11 = sn * s00 + c * s01, sn * s01 + c * s11
        A = m.area0[z]
        f1 = -A * ti.Vector([P00 * B[0, 0] + P01 * B[0, 1], P10 * B[0, 0] + P11 * B[0, 1]])
        f2 = -A * ti.Vector([P00 * B[1, 0] + P01 * B[1, 1], P10 * B[1, 0] + P11 * B[1, 1]])
        return f1, f2

    @ti.func
    def zone(self, z):
        """Corner forces of zone z into ``zf`` (gathered by the nodes: parallel launch)."""
        m = self.m
        f1, f2 = self.zone_corner_forces(z)
        m.zf[3 * z] = -(f1 + f2)
        m.zf[3 * z + 1] = f1
        m.zf[3 * z + 2] = f2

    @ti.func
    def zone_scatter(self, z):
        """Corner forces of zone z added to the nodal sums (serial launch: no race, fixed order)."""
        m = self.m
        f1, f2 = self.zone_corner_forces(z)
        self.fsum[m.zn[z][0]] -= f1 + f2
        self.fsum[m.zn[z][1]] += f1
        self.fsum[m.zn[z][2]] += f2

    @ti.func
    def zone_state(self, z):
        """Cauchy stress (R sigma R^T), out-of-plane stress and strain energy of zone z."""
        m = self.m
        n0, n1, n2 = m.zn[z][0], m.zn[z][1], m.zn[z][2]
        x0 = m.x[n0]
        F = ti.Matrix.cols([m.x[n1] - x0, m.x[n2] - x0]) @ m.Bm[z]
        R = polar_rotation(F)
        eps = biot_strain(F, R)
        sig = hooke_plane_strain(eps, m.lam[z], m.mu[z])
        m.stress[z] = R @ sig @ R.transpose()
        m.szz[z] = out_of_plane_stress(eps, m.lam[z])
        return 0.5 * m.area0[z] * (sig * eps).sum()

    @ti.kernel
    def update_zone_stress(self):
        for z in range(self.m.counts[ZONES]):
            self.zone_state(z)

    @ti.func
    def contact_frame(self, c):
        """Current unit tangent t (along the segment through the neighbouring nodes) and normal n
        of sub-contact c, and the displacement d of its node b relative to its node a."""
        m = self.m
        a, b = m.ca[c], m.cb[c]
        t = m.x[m.cnext[c]] - m.x[m.cprev[c]]
        t = t / t.norm()
        n = ti.Vector([t[1], -t[0]])
        d = (m.x[b] - m.X[b]) - (m.x[a] - m.X[a])
        return t, n, d

    @ti.func
    def contact(self, c, dt, step):
        m = self.m
        a, b = m.ca[c], m.cb[c]
        t, n, d = self.contact_frame(c)
        un = d.dot(n) + m.gap0[c]
        dus = (m.v[b] - m.v[a]).dot(t) * dt
        kn, ks, L = m.kn[c], m.ks[c], m.clen[c]
        sn0, tau0 = m.sn[c], m.tau[c]
        sn_el, tau_el = kn * un, tau0 + ks * dus
        fric = friction_factor(sn_el, m.fric_soft[None])
        st, sn, tau = mohr_coulomb_softening(m.state[c], sn_el, tau_el, m.jt[c], m.coh[c],
                                             m.tanphi[c] * fric, m.jt_r[c], m.coh_r[c], m.tanphi_r[c] * fric)
        if st != INTACT and ti.abs(d.dot(t)) > 2.0 * L:
            # a failed contact whose nodes slid apart by more than its segment no longer touches:
            # it carries nothing (contacts are node pairs; new contacts are not detected)
            sn, tau = 0.0, 0.0
        if st != m.state[c]:
            m.fail_step[c] = step
            m.state[c] = st
        # dissipation = work done on the contact - change of its stored energy (trapezoidal work);
        # on an elastic increment both are equal exactly, so only capped increments are evaluated
        if sn != sn_el or tau != tau_el or sn0 != kn * m.un[c]:
            work = 0.5 * ((sn0 + sn) * (un - m.un[c]) + (tau0 + tau) * dus) * L
            m.d_contact[c] += work - (stored_energy(sn, tau, kn, ks, L) - stored_energy(sn0, tau0, kn, ks, L))
        m.sn[c], m.tau[c], m.un[c] = sn, tau, un
        m.us[c] += dus
        m.cf[c] = -(sn * n + tau * t) * L  # force on node b; node a receives the opposite

    @ti.func
    def platen_node(self, p, dt):
        m = self.m
        i, k = m.pn_node[p], m.pn_which[p]
        nrm = m.plat_normal[k]
        tan = ti.Vector([nrm[1], -nrm[0]])
        pen = m.plat_level[k] - m.x[i].dot(nrm)
        L = m.pn_len[p]
        fn = 0.0
        ft = m.pn_ft[p]
        if pen > 0:
            fn = m.plat_kp[k] * pen * L
            ft -= m.plat_kp[k] * 0.5 * L * m.v[i].dot(tan) * dt
            cap = m.plat_mu[k] * fn
            if ft > cap:
                ft = cap
            if ft < -cap:
                ft = -cap
        else:
            ft = 0.0
        m.pn_fn[p], m.pn_ft[p] = fn, ft
        m.pn_force[p] = fn * nrm + ft * tan

    @ti.func
    def segment(self, s):
        m = self.m
        i, j = m.sg_nodes[s][0], m.sg_nodes[s][1]
        e = m.x[j] - m.x[i]
        m.sg_f[s] = -0.5 * m.sg_p[s] * ti.Vector([e[1], -e[0]]) + 0.5 * e.norm() * m.sg_tr[s]

    @ti.func
    def external_force(self, i):
        """Gravity, pressures and platen forces on node i (from the last evaluation)."""
        m = self.m
        fe = m.mass_real[i] * m.gravity[None]
        for q in range(m.ns_ptr[i], m.ns_ptr[i + 1]):
            fe += m.sg_f[m.ns_idx[q] >> 1]
        for q in range(m.np_ptr[i], m.np_ptr[i + 1]):
            fe += m.pn_force[m.np_idx[q]]
        return fe

    @ti.func
    def internal_force(self, i):
        """Zone and contact forces on node i gathered through the CSR indices (deterministic on
        any thread count)."""
        m = self.m
        fi = ti.Vector([0.0, 0.0])
        for q in range(m.nz_ptr[i], m.nz_ptr[i + 1]):
            fi += m.zf[m.nz_idx[q]]
        for q in range(m.nc_ptr[i], m.nc_ptr[i + 1]):
            k = m.nc_idx[q]
            g = m.cf[k >> 1]
            if k & 1 == 0:
                g = -g
            fi += g
        return fi

    @ti.func
    def node(self, i, dt, alpha):
        self.node_update(i, self.internal_force(i), dt, alpha)

    @ti.func
    def node_scattered(self, i, dt, alpha):
        fi = self.fsum[i]
        self.fsum[i] = ti.Vector([0.0, 0.0])
        self.node_update(i, fi, dt, alpha)

    @ti.func
    def node_update(self, i, fi, dt, alpha):
        """Damped central-difference update of node i under internal force ``fi``."""
        m = self.m
        fe = self.external_force(i)
        f = fi + fe
        m.f[i] = f
        v0 = m.v[i]
        fx = m.fix[i]
        fd = ti.Vector([0.0, 0.0])
        for d in ti.static(range(2)):
            if v0[d] > 0:
                fd[d] = -alpha * ti.abs(f[d])
            elif v0[d] < 0:
                fd[d] = alpha * ti.abs(f[d])
        held = ti.Vector([fx & 1, (fx >> 1) & 1])
        for d in ti.static(range(2)):
            if held[d]:
                fd[d] = 0.0
        v1 = v0 + (f + fd) * (dt / m.mass[i])
        reaction = ti.Vector([0.0, 0.0])
        for d in ti.static(range(2)):
            if held[d]:  # velocity held at its value: the support supplies the reaction
                v1[d] = v0[d]
                reaction[d] = -f[d]
        vm = 0.5 * (v0 + v1)
        m.w_ext[i] += (fe + reaction).dot(vm) * dt
        m.d_damp[i] -= fd.dot(vm) * dt
        m.v[i] = v1
        m.x[i] += v1 * dt

    @ti.func
    def platen_totals(self):
        m = self.m
        for k in range(m.counts[PLATENS]):
            m.plat_force[k] = ti.Vector([0.0, 0.0])
        for p in range(m.counts[PLATEN_NODES]):
            k = m.pn_which[p]
            m.plat_force[k] += m.pn_force[p]

    @ti.func
    def platen_motion(self, dt):
        m = self.m
        for k in range(m.counts[PLATENS]):
            if m.plat_mode[k] == SERVO:
                load = m.plat_force[k].dot(m.plat_normal[k])  # compressive load on the specimen
                v = m.plat_gain[k] * (m.plat_target[k] - load)
                vmax = m.plat_vmax[k]
                v = ti.min(ti.max(v, -vmax), vmax)
                m.plat_vel[k] = v
            m.plat_work[k] += m.plat_force[k].dot(m.plat_normal[k]) * m.plat_vel[k] * dt
            m.plat_level[k] += m.plat_vel[k] * dt

    # ------------------------------------------------------------ launch strategies
    @ti.func
    def serial_step(self, dt, alpha):
        """One whole step as serial loops (inside a kernel that runs many)."""
        m = self.m
        step = ti.cast(m.step_count[None], ti.i32)
        for z in range(m.counts[ZONES]):
            self.zone_scatter(z)
        for c in range(m.counts[CONTACTS]):
            self.contact(c, dt, step)
            self.fsum[m.ca[c]] -= m.cf[c]
        for c in range(m.counts[CONTACTS]):  # second pass: each node sums in the order it gathers (bit-identical)
            self.fsum[m.cb[c]] += m.cf[c]
        for p in range(m.counts[PLATEN_NODES]):
            self.platen_node(p, dt)
        for s in range(m.counts[SEGMENTS]):
            self.segment(s)
        for i in range(m.counts[NODES]):
            self.node_scattered(i, dt, alpha)
        self.platen_totals()
        self.platen_motion(dt)
        m.step_count[None] += 1

    @ti.kernel
    def advance_serial(self, n: ti.i32):
        dt = self.m.dt[None]
        alpha = self.m.damping[None]
        ti.loop_config(serialize=True)
        for _ in range(n):
            self.serial_step(dt, alpha)

    @ti.func
    def count_failed(self):
        m = self.m
        n = 0
        for c in range(m.counts[CONTACTS]):
            if m.state[c] != INTACT:
                n += 1
        return n

    @ti.func
    def unbalanced_ratio(self):
        """Sum over free nodes of |net force| / sum of the magnitudes of the forces on them
        (serial loop: the same sum order on every backend and launch mode)."""
        m = self.m
        num, den = 0.0, 0.0
        for z in range(m.counts[ZONES]):  # the serial step scatters: refresh the per-zone forces
            self.zone(z)
        for i in range(m.counts[NODES]):
            if m.fix[i] == 0:
                mag = (m.mass_real[i] * m.gravity[None]).norm()
                for q in range(m.nz_ptr[i], m.nz_ptr[i + 1]):
                    mag += m.zf[m.nz_idx[q]].norm()
                for q in range(m.nc_ptr[i], m.nc_ptr[i + 1]):
                    mag += m.cf[m.nc_idx[q] >> 1].norm()
                for q in range(m.ns_ptr[i], m.ns_ptr[i + 1]):
                    mag += m.sg_f[m.ns_idx[q] >> 1].norm()
                for q in range(m.np_ptr[i], m.np_ptr[i + 1]):
                    mag += m.pn_force[m.np_idx[q]].norm()
                num += m.f[i].norm()
                den += mag
        r = 0.0
        if den > 0.0:
            r = num / den
        return r

    @ti.kernel
    def _unbalanced_kernel(self) -> float:
        r = 0.0
        ti.loop_config(serialize=True)
        for _ in range(1):
            r = self.unbalanced_ratio()
        return r

    @ti.kernel
    def _relax_serial(self, ratio: float, max_steps: ti.i32, chunk: ti.i32, watch: ti.i32,
                      load_floor: float) -> ti.i32:
        """``relax`` in one launch: chunks of steps until the ratio is below ``ratio`` and (with
        ``watch``) no contact failed during the chunk, or ``max_steps``, or the mean platen load
        is below ``load_floor``."""
        m = self.m
        dt = self.m.dt[None]
        alpha = m.damping[None]
        done = 0
        ti.loop_config(serialize=True)
        for _ in range(1):
            failed = self.count_failed()
            while done < max_steps:
                k = ti.min(chunk, max_steps - done)
                for _j in range(k):
                    self.serial_step(dt, alpha)
                done += k
                now = failed
                if watch:
                    now = self.count_failed()
                if now == failed and self.unbalanced_ratio() < ratio:
                    break
                if m.counts[PLATENS] == 2 and self.mean_platen_load() < load_floor:
                    break
                failed = now
        return done

    @ti.func
    def element_forces(self, dt, step):
        """Zone, contact, platen and pressure forces into their per-element arrays (top-level
        loops when called at a kernel's top level: the parallel launch)."""
        m = self.m
        for z in range(m.counts[ZONES]):
            self.zone(z)
        for c in range(m.counts[CONTACTS]):
            self.contact(c, dt, step)
        for p in range(m.counts[PLATEN_NODES]):
            self.platen_node(p, dt)
        for s in range(m.counts[SEGMENTS]):
            self.segment(s)

    @ti.func
    def mean_platen_load(self):
        m = self.m
        return 0.5 * (m.plat_force[0].dot(m.plat_normal[0]) + m.plat_force[1].dot(m.plat_normal[1]))

    @ti.kernel
    def step_parallel(self):
        m = self.m
        dt = m.dt[None]
        alpha = m.damping[None]
        step = ti.cast(m.step_count[None], ti.i32)
        self.element_forces(dt, step)
        for i in range(m.counts[NODES]):
            self.node(i, dt, alpha)
        ti.loop_config(serialize=True)
        for _ in range(1):
            self.platen_totals()
            self.platen_motion(dt)
            m.step_count[None] += 1

    # ------------------------------------------------------------ quasi-static predictor
    @ti.kernel
    def mark_equilibrium(self, take_increment: ti.i32):
        """Remember the current (relaxed) state as the start of the next increment; with
        ``take_increment``, first keep the displacement since the last mark (nodes and platens)
        as the shape that ``predict`` scales."""
        m = self.m
        for i in range(m.counts[NODES]):
            if take_increment:
                self.dx_pred[i] = m.x[i] - self.x_eq[i]
            self.x_eq[i] = m.x[i]
        for k in range(m.counts[PLATENS]):
            if take_increment:
                self.dl_pred[k] = m.plat_level[k] - self.level_eq[k]
            self.level_eq[k] = m.plat_level[k]

    @ti.func
    def jump(self, i, scale):
        """Displacement of node i in the predictor's jump (held velocity components: none)."""
        m = self.m
        du = scale * self.dx_pred[i]
        for d in ti.static(range(2)):
            if (m.fix[i] >> d) & 1:
                du[d] = 0.0
        return du

    @ti.kernel
    def predict(self, scale: float):
        """Jump every free node and the platens by ``scale`` times the increment kept by
        ``mark_equilibrium`` (the elastic predictor of the next quasi-static increment).

        The jump is one evaluation of the contacts and platens with the velocity that makes it
        (so incremental shear and platen friction see it), after which the model is at rest.
        Energy: the external work of the jump is the trapezoidal rule over it; the work the
        unbalanced force would have done along the jump, 1/2 (f_net before + f_net after) . du,
        and the kinetic energy left are booked as damping dissipation (a dynamic path would have
        turned them into motion that the damping removes); their sum is kept in
        ``predictor_energy``. In the elastic range the jumped state is the equilibrium of the
        next increment up to the geometric nonlinearity, so the relaxation after it is short."""
        m = self.m
        dt = m.dt[None]
        ti.loop_config(serialize=True)
        for _ in range(1):
            step = ti.cast(m.step_count[None], ti.i32)
            f_before = ti.Vector([0.0, 0.0])
            for k in range(m.counts[PLATENS]):
                f_before[k] = m.plat_force[k].dot(m.plat_normal[k])
            booked = 0.0
            for i in range(m.counts[NODES]):  # state before the jump: first halves of the trapezoids
                du = self.jump(i, scale)
                v = m.v[i]
                for d in ti.static(range(2)):
                    if not (m.fix[i] >> d) & 1:  # a held component keeps its velocity
                        booked += 0.5 * m.mass[i] * v[d] * v[d]
                        m.d_damp[i] += 0.5 * m.mass[i] * v[d] * v[d]
                        v[d] = du[d] / dt
                m.w_ext[i] += 0.5 * self.external_force(i).dot(du)
                e = 0.5 * m.f[i].dot(du)
                m.d_damp[i] += e
                booked += e
                m.x[i] += du
                m.v[i] = v
            dl = ti.Vector([0.0, 0.0])
            for k in range(m.counts[PLATENS]):
                dl[k] = scale * self.dl_pred[k]
                m.plat_level[k] += dl[k]
            self.element_forces(dt, step)
            for i in range(m.counts[NODES]):  # state after it: second halves, then at rest
                du = self.jump(i, scale)
                fe1 = self.external_force(i)
                f1 = fe1 + self.internal_force(i)
                m.f[i] = f1
                m.w_ext[i] += 0.5 * fe1.dot(du)
                e = 0.5 * f1.dot(du)
                m.d_damp[i] += e
                booked += e
                for d in ti.static(range(2)):
                    if not (m.fix[i] >> d) & 1:
                        m.v[i][d] = 0.0
            self.predictor_energy[None] += booked
            self.platen_totals()
            for k in range(m.counts[PLATENS]):
                m.plat_work[k] += 0.5 * (f_before[k] + m.plat_force[k].dot(m.plat_normal[k])) * dl[k]

    # ------------------------------------------------------------ diagnostics
    @ti.kernel
    def _energies(self):
        m = self.m
        for k in range(8):
            self.energy_out[k] = 0.0
        ti.loop_config(serialize=True)
        for z in range(m.counts[ZONES]):
            self.energy_out[0] += self.zone_state(z)
        ti.loop_config(serialize=True)
        for c in range(m.counts[CONTACTS]):
            self.energy_out[1] += stored_energy(m.sn[c], m.tau[c], m.kn[c], m.ks[c], m.clen[c])
            self.energy_out[2] += m.d_contact[c]
        ti.loop_config(serialize=True)
        for i in range(m.counts[NODES]):
            self.energy_out[3] += 0.5 * m.mass[i] * m.v[i].norm_sqr()
            self.energy_out[4] += m.w_ext[i]
            self.energy_out[5] += m.d_damp[i]
        ti.loop_config(serialize=True)
        for p in range(m.counts[PLATEN_NODES]):
            k = m.pn_which[p]
            pen = m.plat_level[k] - m.x[m.pn_node[p]].dot(m.plat_normal[k])
            if pen > 0:
                self.energy_out[6] += 0.5 * m.plat_kp[k] * pen * pen * m.pn_len[p]


class Solver:
    """Drives one model: explicit steps, relaxation, health checks, energy account, platens."""

    def __init__(self, model):
        self.m = model
        model._solver = self
        store = model._store
        if store.kernels is None:
            store.kernels = StepKernels(store)
        self.k = store.kernels
        s = model.settings
        self.alpha = float(s.local_damping)
        store.damping[None] = self.alpha
        if s.parallel is None:
            self.parallel = model.N >= PARALLEL_THRESHOLD_NODES
        else:
            self.parallel = bool(s.parallel)
        for name in storage.SOLVER_FIELDS:  # the solver's state, by name (checkpoints)
            setattr(self, name, getattr(store, name))

    def update_zone_stress(self) -> None:
        """Fill the model's ``stress`` and ``szz`` for the current state."""
        self.k.update_zone_stress()

    def mark_equilibrium(self, take_increment: bool) -> None:
        self.k.mark_equilibrium(int(bool(take_increment)))
    mark_equilibrium.__doc__ = StepKernels.mark_equilibrium.__doc__

    def predict(self, scale: float) -> None:
        self.k.predict(float(scale))
    predict.__doc__ = StepKernels.predict.__doc__

    def advance(self, n_steps: int) -> None:
        """Advance ``n_steps`` explicit steps."""
        n_steps = int(n_steps)
        if self.parallel:
            for _ in range(n_steps):
                self.k.step_parallel()
        else:
            chunk = int(self.m.settings.steps_per_launch)
            done = 0
            while done < n_steps:
                k = min(chunk, n_steps - done)
                self.k.advance_serial(k)
                done += k

    def relax(self, ratio: float, max_steps: int, chunk: int = 100, watch_failures: bool = True,
              load_floor: float = -math.inf) -> int:
        """Step until the unbalanced force ratio is below ``ratio`` (and, with
        ``watch_failures``, no contact failed during the last chunk), or ``max_steps``, or the
        mean load of two platens falls below ``load_floor`` [N/m] (a post-peak collapse that
        ends the test). Returns the number of steps taken."""
        if not self.parallel:
            return int(self.k._relax_serial(float(ratio), int(max_steps), int(chunk), int(bool(watch_failures)),
                                          float(load_floor)))
        done = 0
        failed = self.n_failed()
        while done < max_steps:
            k = min(chunk, max_steps - done)
            self.advance(k)
            done += k
            now = self.n_failed() if watch_failures else failed
            if now == failed and self.unbalanced_force_ratio() < ratio:
                break
            if self.m.n_platens == 2 and 0.5 * (self.platen_load(0) + self.platen_load(1)) < load_floor:
                break
            failed = now
        return done

    def check_health(self, folder=None, max_overlap_ratio: float = 0.5):
        """Raise :class:`NumericalError` on NaN/inf positions or velocities, on a node moving more
        than a quarter of the shortest contact per step, or on a contact squeezed beyond
        ``max_overlap_ratio`` of its tributary length (far outside its elastic range: an
        unstable step or a loading far too fast). Contact lengths are taken as at least a tenth
        of the median: a sliver contact (an edge the tessellation could not collapse, e.g. 1e-8 m
        at a boundary corner) would otherwise raise false alarms. With ``folder``, the state is
        saved to ``folder/failed_state.npz`` first."""
        import numpy as np
        m = self.m
        x = m.x.to_numpy()[: m.N]
        v = m.v.to_numpy()[: m.N]
        bad = ~(np.isfinite(x).all(1) & np.isfinite(v).all(1))
        sc_length = m.assembly.sc_length
        length = np.maximum(sc_length, 0.1 * np.median(sc_length)) if len(sc_length) else sc_length
        problem = None
        if bad.any():
            i = int(np.argmax(bad))
            problem = (f"non-finite position or velocity at node {i} (grain {int(m.assembly.node_grain[i])}) "
                       f"after step {self.steps}")
        elif np.abs(v).max() * float(m.dt[None]) > 0.25 * length.min(initial=np.inf):
            i = int(np.argmax(np.abs(v).max(axis=1)))
            problem = (f"node {i} (grain {int(m.assembly.node_grain[i])}) moves {np.abs(v[i]).max() * m.dt[None]:.3g} m "
                       f"per step, more than a quarter of the shortest contact, after step {self.steps}: the run is "
                       f"unstable (time step above the stable limit or loading far too fast)")
        else:
            un = m.un.to_numpy()[: m.C]
            active = (m.contact_states() == 0) | (m.sn.to_numpy()[: m.C] < 0)  # carrying a normal force
            ratio = np.where(active, -un / length, 0.0)
            if ratio.max(initial=0.0) > max_overlap_ratio:
                c = int(np.argmax(ratio))
                g = m.assembly.sc_grains[c]
                problem = (f"contact {c} between grains {int(g[0])} and {int(g[1])} overlaps by {-un[c]:.3g} m, "
                           f"{ratio[c]:.2f} of its length, after step {self.steps}: the run is unstable "
                           f"(time step above the stable limit or loading far too fast)")
        if problem:
            if folder is not None:
                import pathlib
                pathlib.Path(folder).mkdir(parents=True, exist_ok=True)
                np.savez(pathlib.Path(folder) / "failed_state.npz", x=x, v=v, un=m.un.to_numpy()[: m.C],
                         state=m.contact_states(), step=self.steps)
                problem += f"; state saved to {folder}/failed_state.npz"
            raise NumericalError(problem)

    def n_failed(self) -> int:
        c = self.m.failed_counts()
        return c["tension"] + c["shear"]

    def energies(self) -> dict:
        """Energy account [J/m]: strain energy in zones and contacts, contact dissipation
        (fracture and friction), kinetic energy, external work on the nodes, damping
        dissipation; ``balance_error`` = (work - stored - dissipated - kinetic) / work."""
        self.k._energies()
        e = self.energy_out.to_numpy()
        out = {"zone_strain": e[0], "contact_strain": e[1], "contact_dissipated": e[2], "kinetic": e[3],
               "external_work": e[4], "damping_dissipated": e[5], "platen_spring": e[6],
               "platen_work": float(sum(self.m.plat_work[k] for k in range(self.m.n_platens)))}
        acc = e[0] + e[1] + e[2] + e[3] + e[5]
        out["balance_error"] = (e[4] - acc) / e[4] if e[4] != 0 else 0.0
        return {k: float(v) for k, v in out.items()}

    def unbalanced_force_ratio(self) -> float:
        """Sum of |net nodal force| over sum of nodal force magnitudes (0 at equilibrium)."""
        return float(self.k._unbalanced_kernel())

    # ------------------------------------------------------------ control
    def set_platen_velocity(self, k: int, v: float):
        self.m.plat_mode[k] = 0
        self.m.plat_vel[k] = float(v)

    def set_platen_servo(self, k: int, target_load_n_per_m: float, gain: float, vmax: float):
        self.m.plat_mode[k] = SERVO
        self.m.plat_target[k] = float(target_load_n_per_m)
        self.m.plat_gain[k] = float(gain)
        self.m.plat_vmax[k] = float(vmax)

    def platen_load(self, k: int) -> float:
        """Compressive load the platen exerts on the specimen [N/m] (positive in compression)."""
        f = self.m.plat_force[k]
        nrm = self.m.plat_normal[k]
        return float(f[0] * nrm[0] + f[1] * nrm[1])

    def platen_level(self, k: int) -> float:
        return float(self.m.plat_level[k])

    @property
    def steps(self) -> int:
        return int(self.m.step_count[None])
