"""The model state: struct-of-arrays Taichi fields for nodes, zones, sub-contacts, platens
and loaded boundary segments, built once from an :class:`~taichi_rock.geometry.Assembly`.

Static data (reference geometry, connectivity, material) is written once; evolving data
(positions, velocities, contact stresses and states, energy accumulators) changes per step.
All fields use Taichi's default float (f64 unless the runtime was initialised with f32).
Node-to-element CSR indices let each node gather its forces, so a step is deterministic
on any backend and thread count.
"""
from __future__ import annotations

import math

import numpy as np
import taichi as ti

from . import runtime, storage
from .loading import Loading, node_boundary_lengths
from .params import SolverSettings


def _csr(n_rows: int, rows: np.ndarray, values: np.ndarray):
    order = np.argsort(rows, kind="stable")
    ptr = np.zeros(n_rows + 1, dtype=np.int64)
    np.add.at(ptr, rows + 1, 1)
    return np.cumsum(ptr).astype(np.int32), values[order].astype(np.int32)


@ti.data_oriented
class Model:
    """Taichi fields of one model. Units SI; sizes: N nodes, Z zones, C sub-contacts,
    P platen nodes, S loaded segments. The fields are pooled (``taichi_rock.storage``): their
    capacity may exceed these sizes, ``to_numpy`` / ``from_numpy`` see the live rows, and they
    belong to this model only while it exists.

    nodes  : X, x (N, 2) reference / current position [m]; v (N, 2) velocity [m per time unit];
             f (N, 2) net force before damping [N/m];
             mass, mass_real (N,) [kg/m]; fix (N,) bit mask (1 x, 2 y) of components whose velocity is held; w_ext, d_damp (N,)
             external work and damping dissipation accumulated [J/m]
    zones  : zn (Z, 3) nodes; Bm (Z) inverse reference edge matrix; area0 (Z) [m^2];
             lam, mu (Z) Lame constants [Pa]; stress (Z) Cauchy stress, tension positive [Pa]
             (filled on request, not per step); szz (Z) out-of-plane stress [Pa];
             zf (3Z, 2) corner forces, zone z corner k at 3z + k [N/m]
    contacts: ca, cb, cprev, cnext (C); clen (C) tributary length [m]; kn, ks [Pa/m];
             jt, coh, tanphi, jt_r, coh_r, tanphi_r strengths [Pa]; state (C) 0/1/2;
             fail_step (C) step of failure (-1 intact); sn, tau (C) stresses [Pa];
             un (C) normal displacement [m]; us (C) accumulated shear displacement [m];
             cf (C, 2) force on node b [N/m]; d_contact (C) dissipated energy [J/m];
             gap0 (C) initial aperture of pre-existing open microcracks [m], added to the
             normal opening (taichi_rock.gap.effects, off by default); fric_soft () 1/sigma_h
             [1/Pa] of normal-stress-dependent friction tan(phi) / (1 + max(-sigma_n, 0)
             fric_soft) (asperity degradation: the rock's friction_halving_stress_pa, plus
             the gap effect)
    platens: pn_node, pn_which (P); pn_len [m]; pn_fn, pn_ft [N/m]; pn_force (P, 2);
             plat_level, plat_vel, plat_kp, plat_mu, plat_mode, plat_target (2);
             plat_force (2, 2) total force on the specimen [N/m]; plat_normal (2, 2)
    segments: sg_nodes (S, 2); sg_p pressure [Pa]; sg_tr (S, 2) fixed-direction traction [Pa];
             sg_f (S, 2) force per end node
    """

    def __init__(self, assembly, loading: Loading, settings: SolverSettings = SolverSettings()):
        runtime.ensure()
        loading.validate(assembly)
        self.assembly, self.loading, self.settings = assembly, loading, settings
        a = assembly
        N, Z, C = a.n_nodes, a.n_zones, a.n_subcontacts
        self.N, self.Z, self.C = N, Z, C
        plats = loading.platens
        pn_node = np.concatenate([p.nodes for p in plats]).astype(np.int64) if plats else np.zeros(0, np.int64)
        pn_which = np.concatenate([np.full(len(p.nodes), k) for k, p in enumerate(plats)]) if plats else \
            np.zeros(0, np.int64)
        self.P = len(pn_node)
        self.n_platens = len(plats)
        seg_p = np.zeros(len(a.seg_nodes))
        for tag, p in loading.pressures.items():
            seg_p[a.seg_tag == a.tags.index(tag)] = p
        loaded = np.nonzero(np.ones(len(a.seg_nodes), bool))[0]
        self.S = len(loaded)
        # the fields (see the class docstring) come from a pool shared by models of similar size
        # (taichi_rock.storage: the step's kernels are compiled once per size, not per model)
        self._store = storage.acquire(self, {"N": N, "Z": Z, "C": C, "P": self.P, "S": self.S}, self.n_platens)
        for name in storage.MODEL_FIELDS:
            setattr(self, name, getattr(self._store, name))
        # node -> element CSR
        zn = a.zone_nodes
        self.nz_ptr_np, self.nz_idx_np = _csr(N, zn.ravel(), np.arange(3 * Z))
        rows = np.concatenate([a.sc_a, a.sc_b])
        vals = np.concatenate([2 * np.arange(C), 2 * np.arange(C) + 1])
        self.nc_ptr_np, self.nc_idx_np = _csr(N, rows, vals)
        sg = a.seg_nodes[loaded]
        self.ns_ptr_np, self.ns_idx_np = _csr(N, sg.ravel(), np.arange(2 * self.S))
        self.np_ptr_np, self.np_idx_np = _csr(N, pn_node, np.arange(self.P))
        self._fill(a, loading, settings, pn_node, pn_which, sg, seg_p[loaded])

    # ------------------------------------------------------------------ build
    def _fill(self, a, loading, settings, pn_node, pn_which, sg, seg_p):
        N, C = self.N, self.C
        X = a.node_ref
        self.X.from_numpy(X)
        self.x.from_numpy(X)
        self.v.from_numpy(np.zeros_like(X))
        zn = a.zone_nodes
        self.zn.from_numpy(zn.astype(np.int32))
        p = X[zn]
        Dm = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)  # columns are edges
        self.Bm.from_numpy(np.linalg.inv(Dm))
        area = 0.5 * np.linalg.det(Dm)
        if np.any(area <= 0):
            raise ValueError("assembly has zones with non-positive area")
        self.area0.from_numpy(area)
        mins = [a.rock.minerals[m] for m in a.grain_mineral[a.zone_grain]]
        lam = np.array([m.lame_lambda_pa for m in mins])
        mu = np.array([m.shear_modulus_pa for m in mins])
        rho = np.array([m.density_kg_m3 for m in mins])
        self.lam.from_numpy(lam)
        self.mu.from_numpy(mu)
        # contacts
        for fld, arr in ((self.ca, a.sc_a), (self.cb, a.sc_b), (self.cprev, a.sc_prev), (self.cnext, a.sc_next)):
            fld.from_numpy(arr.astype(np.int32))
        self.clen.from_numpy(a.sc_length)
        tp = a.type_params
        t = a.sc_type
        get = lambda name: np.array([getattr(q, name) for q in tp])[t]  # noqa: E731
        kn, ks = get("normal_stiffness_pa_per_m"), get("shear_stiffness_pa_per_m")
        if a.sc_stiffness_scale is not None:  # a graded tessellation (geometry.graded_stiffness_scale)
            kn, ks = kn * a.sc_stiffness_scale, ks * a.sc_stiffness_scale
        self.kn.from_numpy(kn)
        self.ks.from_numpy(ks)
        self.jt.from_numpy(get("tensile_strength_pa"))
        self.coh.from_numpy(get("cohesion_pa"))
        self.tanphi.from_numpy(np.tan(np.radians(get("friction_angle_deg"))))
        self.jt_r.from_numpy(get("residual_tensile_strength_pa"))
        self.coh_r.from_numpy(get("residual_cohesion_pa"))
        self.tanphi_r.from_numpy(np.tan(np.radians(get("residual_friction_angle_deg"))))
        sh = a.rock.friction_halving_stress_pa
        self.fric_soft[None] = 0.0 if sh is None else 1.0 / sh
        self.fail_step.from_numpy(np.full(C, -1, np.int32))
        # platens
        Lb = node_boundary_lengths(a)
        kn_mean = float(np.mean([q.normal_stiffness_pa_per_m for q in tp])) if tp else 1e13
        if self.P:
            self.pn_node.from_numpy(pn_node.astype(np.int32))
            self.pn_which.from_numpy(pn_which.astype(np.int32))
            self.pn_len.from_numpy(Lb[pn_node])
        for k, pl in enumerate(loading.platens):
            nrm = np.asarray(pl.normal, float)
            self.plat_normal[k] = nrm.tolist()
            lvl = float(np.min(X[pl.nodes] @ nrm)) if len(pl.nodes) else 0.0
            self.plat_level[k] = lvl
            self.plat_vel[k] = pl.velocity
            self.plat_kp[k] = pl.stiffness_pa_per_m or kn_mean
            self.plat_mu[k] = math.tan(math.radians(pl.friction_deg))
        # loaded segments
        if self.S:
            self.sg_nodes.from_numpy(sg.astype(np.int32))
            self.sg_p.from_numpy(seg_p)
            tr = np.zeros((self.S, 2))
            for tag, t in loading.tractions.items():
                tr[a.seg_tag == a.tags.index(tag)] = t
            self.sg_tr.from_numpy(tr)
        self.gravity[None] = list(loading.gravity_m_s2)
        fix = np.zeros(N, np.int32)
        for k, m in loading.fixed.items():
            fix[int(k)] = int(m)
        self.fix.from_numpy(fix)
        for fld, arr in ((self.nz_ptr, self.nz_ptr_np), (self.nz_idx, self.nz_idx_np), (self.nc_ptr, self.nc_ptr_np),
                         (self.nc_idx, self.nc_idx_np), (self.ns_ptr, self.ns_ptr_np), (self.ns_idx, self.ns_idx_np),
                         (self.np_ptr, self.np_ptr_np), (self.np_idx, self.np_idx_np)):
            if len(arr):
                fld.from_numpy(arr)
        # masses and time step
        m_real = np.zeros(N)
        np.add.at(m_real, zn.ravel(), np.repeat(rho * area / 3.0, 3))
        self.mass_real_np = m_real
        k = self._gershgorin_stiffness(X, zn, area, lam, mu, a, kn, ks, Lb, pn_node, loading)
        self.stiffness_np = k
        # local damping scales a decelerating node's force by up to (1 + alpha): the stable step
        # must allow for it (seen: alpha = 0.8 went unstable on a regular ring mesh without it)
        k = k * (1.0 + settings.local_damping)
        if settings.mass_scaling:
            dt = 1.0
            m = k / (4.0 * settings.safety ** 2)
        else:
            dt = settings.safety * float(np.min(2.0 * np.sqrt(m_real / k)))
            m = m_real
        self.critical_dt = dt / settings.safety
        if settings.dt_override is not None:  # for tests of the stability check only
            dt = float(settings.dt_override)
        self.dt[None] = dt
        self.mass.from_numpy(m)
        self.mass_real.from_numpy(m_real)

    def _gershgorin_stiffness(self, X, zn, area, lam, mu, a, kn, ks, Lb, pn_node, loading):
        """Row-sum bound of the stiffness seen by each node (for the critical time step)."""
        p = X[zn]
        Bm = np.linalg.inv(np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2))
        g1, g2 = Bm[:, 0, :], Bm[:, 1, :]
        grads = np.stack([-(g1 + g2), g1, g2], axis=1)  # (Z, 3, 2)
        Bmat = np.zeros((len(zn), 3, 6))
        Bmat[:, 0, 0::2] = grads[:, :, 0]
        Bmat[:, 1, 1::2] = grads[:, :, 1]
        Bmat[:, 2, 0::2] = grads[:, :, 1]
        Bmat[:, 2, 1::2] = grads[:, :, 0]
        D = np.zeros((len(zn), 3, 3))
        D[:, 0, 0] = D[:, 1, 1] = lam + 2 * mu
        D[:, 0, 1] = D[:, 1, 0] = lam
        D[:, 2, 2] = mu
        Ke = area[:, None, None] * np.einsum("zki,zkl,zlj->zij", Bmat, D, Bmat)
        rs = np.abs(Ke).sum(axis=2).reshape(len(zn), 3, 2).max(axis=2)
        k = np.zeros(len(X))
        np.add.at(k, zn.ravel(), rs.ravel())
        kc = 2.0 * (kn + ks) * a.sc_length
        np.add.at(k, a.sc_a, kc)
        np.add.at(k, a.sc_b, kc)
        if len(pn_node):
            kp = np.concatenate([np.full(len(pl.nodes), (pl.stiffness_pa_per_m or float(np.mean(kn))) *
                                         (1 + 0.5)) for pl in loading.platens])
            np.add.at(k, pn_node, 2.0 * kp * Lb[pn_node])
        return k

    def _set_on_boundary(self, fld, tag: str, value) -> None:
        a = self.assembly
        if tag not in a.tags:
            raise ValueError(f"unknown boundary {tag!r}; boundaries: {a.tags}")
        arr = fld.to_numpy()
        arr[: self.S][a.seg_tag == a.tags.index(tag)] = value
        fld.from_numpy(arr)

    def set_pressure(self, tag: str, pressure_pa: float) -> None:
        """Set the pressure (Pa, compression positive; negative pulls) on the free boundary ``tag``."""
        self._set_on_boundary(self.sg_p, tag, pressure_pa)

    def set_traction(self, tag: str, traction_pa) -> None:
        """Set a fixed-direction traction (t_x, t_y) in Pa on the free boundary ``tag``."""
        self._set_on_boundary(self.sg_tr, tag, traction_pa)

    def set_segment_loads(self, pressure_pa, traction_pa) -> None:
        """Set the pressure (n_seg,) and the fixed-direction traction (n_seg, 2) of every free-boundary
        segment at once, Pa (e.g. ``loading.segment_loads``: the tractions of a stress field)."""
        pressure_pa, traction_pa = np.asarray(pressure_pa, float), np.asarray(traction_pa, float)
        if pressure_pa.shape != (self.S,) or traction_pa.shape != (self.S, 2):
            raise ValueError(f"segment loads: pressure {pressure_pa.shape} and traction {traction_pa.shape} must "
                             f"be ({self.S},) and ({self.S}, 2), one per free-boundary segment")
        for fld, val in ((self.sg_p, pressure_pa), (self.sg_tr, traction_pa)):
            arr = fld.to_numpy()
            arr[: self.S] = val
            fld.from_numpy(arr)

    # ------------------------------------------------------------------ access
    def positions(self) -> np.ndarray:
        return self.x.to_numpy()[: self.N]

    def displacements(self) -> np.ndarray:
        return self.positions() - self.assembly.node_ref

    def contact_states(self) -> np.ndarray:
        return self.state.to_numpy()[: self.C]

    def failed_counts(self) -> dict:
        """Sub-contacts intact / failed in tension / in shear; with breakable grains also how many of
        the failed ones are intra-granular (``intra_tension``, ``intra_shear``)."""
        s = self.contact_states()
        out = {"intact": int(np.sum(s == 0)), "tension": int(np.sum(s == 1)), "shear": int(np.sum(s == 2))}
        intra = self.assembly.intra_subcontacts()
        if intra.any():
            out.update(intra_tension=int(np.sum(s[intra] == 1)), intra_shear=int(np.sum(s[intra] == 2)))
        return out

    def zone_stress(self) -> np.ndarray:
        """Cauchy stress of every zone (Z, 2, 2) [Pa], tension positive, at the current state."""
        if getattr(self, "_solver", None) is not None:
            self._solver.update_zone_stress()
        return self.stress.to_numpy()[: self.Z]

    def memory_bytes(self) -> int:
        fb = 8 if runtime.current()["precision"] != "f32" else 4
        return int(self.N * (11 * fb + 4) + self.Z * (3 * 4 + 15 * fb) + self.C * (6 * 4 + 17 * fb))
