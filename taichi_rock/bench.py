"""``taichi-rock bench``: throughput of the stepping loop on a rectangular model of N grains.

Prints one JSON object on stdout. ``bytes_per_step`` is a model of the memory one step must
move (each field read or written once per element, see ``BYTES``); the achieved bandwidth
is that over the measured step time. The phase split times each pass alone in a serial
kernel (zones, sub-contacts, nodes, platens + pressures); ``--floor`` adds the same phases of a
physics-free floor step (``floor_phase_times``) to set them against.
"""

import json
import math
import os
import time

import numpy as np
import taichi as ti

from . import geometry, rocks, runtime
from .loading import Loading, flat_platens
from .model import Model
from .solver import Solver

# Bytes one step must move per element (f64, i32 indices), each field touched once:
# zone: 3 node ids 12, 3 positions 48, inverse reference matrix 32, area and Lame constants 24;
# sub-contact: 4 node ids 16, 4 positions 64, 2 reference positions 32, 2 velocities 32, 14 scalars
#   and the state read 116, 4 scalars and the force written 48;
# node: force sum read and cleared 32, 2 masses 16, fixity 4, pressure/platen CSR pointers 16,
#   position and velocity read and written 64, net force written 16, work and damping accumulators 32.
# The parallel launch gathers instead of summing: zones also write their corner forces (48) and
# every node reads its zone and contact forces with their CSR indices (20 B per reference) and
# two more pointers, without the force sum.
BYTES = {"zone": 12 + 48 + 32 + 24, "subcontact": 16 + 64 + 32 + 32 + 116 + 48, "node": 32 + 16 + 4 + 16 + 64 + 16 + 32}


def bytes_per_step(model, parallel: bool) -> int:
    """Modelled memory traffic of one step (see ``BYTES``)."""
    n = BYTES["zone"] * model.Z + BYTES["subcontact"] * model.C + BYTES["node"] * model.N
    if parallel:
        n += 48 * model.Z + (16 - 32) * model.N + 20 * (3 * model.Z + 2 * model.C)
    return n


def build_model(n_grains: int, seed: int = 0, zone_edge=None, lloyd_iterations: int = 5):
    rock = rocks.load("coconino")
    d1 = rock.grain_edge_m
    area = n_grains * 1.5 * math.sqrt(3) * d1 * d1
    w = math.sqrt(area / 2.0)
    asm = geometry.build(geometry.rectangle(w, 2 * w), rock, seed=seed, d1=d1, d2=zone_edge,
                         lloyd_iterations=lloyd_iterations)
    model = Model(asm, Loading(platens=flat_platens(asm)))
    return asm, model


def phase_times(model, solver, steps: int) -> dict:
    m, s = model, solver.k

    @ti.kernel
    def zones(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for z in range(m.Z):
                s.zone_scatter(z)

    @ti.kernel
    def contacts(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for c in range(m.C):
                s.contact(c, 1.0, 0)
                s.fsum[m.ca[c]] -= m.cf[c]
            for c in range(m.C):
                s.fsum[m.cb[c]] += m.cf[c]

    @ti.kernel
    def nodes(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for i in range(m.N):
                s.node_scattered(i, 0.0, 0.8)  # dt = 0: forces summed, state unchanged

    @ti.kernel
    def boundary(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for p in range(m.P):
                s.platen_node(p, 1.0)
            for q in range(m.S):
                s.segment(q)

    out = {}
    for name, k in (("zones", zones), ("subcontacts", contacts), ("nodes", nodes), ("platens_pressures", boundary)):
        k(1)
        t = time.perf_counter()
        k(steps)
        out[name] = (time.perf_counter() - t) / steps
    return out


def floor_phase_times(model, steps: int) -> dict:
    """Time per step of each phase of a *floor* step on the same model and memory order: the
    least arithmetic and memory traffic any deformable-block step must do, to set the solver's
    phase times against (a lower bound, never used to simulate). Phases:

    - ``zones_small_strain``: linear CST stress from the displacement gradient (no rotation) and
      its corner forces scattered onto the nodes;
    - ``subcontacts_fixed_normal``: a linear spring on the total relative displacement along a
      normal fixed at the reference state, force scattered onto both nodes;
    - ``subcontacts_elastic``: the solver's contact kinematics without its strength law: tangent
      from the current positions of the neighbouring nodes, normal gap, shear increment from the
      relative velocity, stresses and displacements stored, force stored and scattered;
    - ``nodes_undamped``: v += f dt / m, x += v dt, force sum cleared (no damping, supports,
      external forces or energy account).

    Run with dt = 0 so that the model's state is unchanged."""
    m, s = model, model._solver.k
    fsum = s.fsum
    nrm = ti.Vector.field(2, float, shape=max(m.C, 1))

    @ti.kernel
    def reference_normals():
        for c in range(m.C):
            t = m.X[m.cnext[c]] - m.X[m.cprev[c]]
            t = t / t.norm()
            nrm[c] = ti.Vector([t[1], -t[0]])

    @ti.kernel
    def zones_small_strain(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for z in range(m.Z):
                n0, n1, n2 = m.zn[z][0], m.zn[z][1], m.zn[z][2]
                u0 = m.x[n0] - m.X[n0]
                e1 = m.x[n1] - m.X[n1] - u0
                e2 = m.x[n2] - m.X[n2] - u0
                B = m.Bm[z]
                g00 = e1[0] * B[0, 0] + e2[0] * B[1, 0]
                g01 = e1[0] * B[0, 1] + e2[0] * B[1, 1]
                g10 = e1[1] * B[0, 0] + e2[1] * B[1, 0]
                g11 = e1[1] * B[0, 1] + e2[1] * B[1, 1]
                lam, mu = m.lam[z], m.mu[z]
                tr = lam * (g00 + g11)
                s00, s11, s01 = tr + 2.0 * mu * g00, tr + 2.0 * mu * g11, mu * (g01 + g10)
                A = m.area0[z]
                f1 = -A * ti.Vector([s00 * B[0, 0] + s01 * B[0, 1], s01 * B[0, 0] + s11 * B[0, 1]])
                f2 = -A * ti.Vector([s00 * B[1, 0] + s01 * B[1, 1], s01 * B[1, 0] + s11 * B[1, 1]])
                fsum[n0] -= f1 + f2
                fsum[n1] += f1
                fsum[n2] += f2

    @ti.kernel
    def subcontacts_fixed_normal(n: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for c in range(m.C):
                a, b = m.ca[c], m.cb[c]
                nc = nrm[c]
                t = ti.Vector([-nc[1], nc[0]])
                d = (m.x[b] - m.X[b]) - (m.x[a] - m.X[a])
                f = -(m.kn[c] * d.dot(nc) * nc + m.ks[c] * d.dot(t) * t) * m.clen[c]
                fsum[a] -= f
                fsum[b] += f

    @ti.kernel
    def subcontacts_elastic(n: ti.i32, dt: float):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for c in range(m.C):
                a, b = m.ca[c], m.cb[c]
                t, nc, d = s.contact_frame(c)
                un = d.dot(nc) + m.gap0[c]
                dus = (m.v[b] - m.v[a]).dot(t) * dt
                sn, tau = m.kn[c] * un, m.tau[c] + m.ks[c] * dus
                m.sn[c], m.tau[c], m.un[c] = sn, tau, un
                m.us[c] += dus
                f = -(sn * nc + tau * t) * m.clen[c]
                m.cf[c] = f
                fsum[a] -= f
                fsum[b] += f

    @ti.kernel
    def nodes_undamped(n: ti.i32, dt: float):
        ti.loop_config(serialize=True)
        for _ in range(n):
            for i in range(m.N):
                v = m.v[i] + fsum[i] * (dt / m.mass[i])
                fsum[i] = ti.Vector([0.0, 0.0])
                m.v[i] = v
                m.x[i] += v * dt

    reference_normals()
    state = {k: getattr(m, k).to_numpy() for k in ("sn", "tau", "un", "us", "cf")}
    out = {}
    for name, k, args in (("zones_small_strain", zones_small_strain, ()),
                          ("subcontacts_fixed_normal", subcontacts_fixed_normal, ()),
                          ("subcontacts_elastic", subcontacts_elastic, (0.0,)),
                          ("nodes_undamped", nodes_undamped, (0.0,))):
        k(1, *args)
        t = time.perf_counter()
        k(steps, *args)
        ti.sync()
        out[name] = (time.perf_counter() - t) / steps
    for k, v in state.items():  # the elastic floor wrote the contact state: put it back
        getattr(m, k).from_numpy(v)
    fsum.fill(0.0)
    return out


def bench(n_grains: int, steps: int, arch="cpu", precision="f64", threads=None, parallel=None, zone_edge=None,
          phases=True, floor=False) -> dict:
    runtime.init(arch, precision, threads)
    t0 = time.perf_counter()
    asm, model = build_model(n_grains, zone_edge=zone_edge)
    t_build = time.perf_counter() - t0
    solver = Solver(model)
    if parallel is not None:
        solver.parallel = bool(parallel)
    solver.set_platen_velocity(0, 1e-9)
    solver.set_platen_velocity(1, 1e-9)
    solver.advance(min(steps, 200))  # compile and warm up
    t = time.perf_counter()
    solver.advance(steps)
    ti.sync()
    wall = time.perf_counter() - t
    st = wall / steps
    nbytes = bytes_per_step(model, solver.parallel)
    if precision == "f32":
        nbytes = int(nbytes * 0.6)  # floats halve, indices and flags stay: about 0.6 of the f64 traffic
    res = {"grains": asm.n_grains, "zones": model.Z, "nodes": model.N, "subcontacts": model.C, "steps": steps,
           "wall_s": wall, "step_time_s": st, "subcontact_updates_per_s": model.C / st,
           "zone_updates_per_s": model.Z / st, "grain_steps_per_s": asm.n_grains / st,
           "element_updates_per_s": (model.Z + model.C + model.N) / st,
           "bytes_per_step": nbytes, "achieved_bandwidth_gb_s": nbytes / st / 1e9,
           "backend": arch, "precision": precision, "fast_math": runtime.current()["fast_math"],
           "parallel": solver.parallel, "threads": threads or os.cpu_count(), "build_s": t_build}
    if phases:
        res["phase_time_s"] = phase_times(model, solver, max(1, min(steps, 500)))
    if floor:
        ft = floor_phase_times(model, max(1, min(steps, 2000)))
        res["floor_phase_time_s"] = ft
        fs = ft["zones_small_strain"] + ft["subcontacts_fixed_normal"] + ft["nodes_undamped"]
        fe = ft["zones_small_strain"] + ft["subcontacts_elastic"] + ft["nodes_undamped"]
        res["floor_step_time_s"] = fs
        res["floor_subcontact_updates_per_s"] = model.C / fs
        res["floor_elastic_contacts_subcontact_updates_per_s"] = model.C / fe
    return res


def memory_bandwidth_gb_s(n_bytes: int = 400_000_000) -> float:
    """Sustained copy bandwidth of this machine (NumPy array copy: read + write)."""
    a = np.ones(n_bytes // 8)
    b = np.empty_like(a)
    np.copyto(b, a)
    best = 0.0
    for _ in range(3):
        t = time.perf_counter()
        np.copyto(b, a)
        best = max(best, 2 * a.nbytes / (time.perf_counter() - t) / 1e9)
    return best


def main(args) -> int:
    if getattr(args, "fast_math", False):
        os.environ[runtime.FAST_MATH_ENV] = "1"
    sizes = args.grains or [500, 5000, 50000]
    out = []
    for n in sizes:
        out.append(bench(n, args.steps, args.arch, args.precision, args.threads,
                         None if args.launch == "auto" else args.launch == "parallel", zone_edge=args.zone_edge,
                         phases=not args.no_phases, floor=args.floor))
    if args.memory:
        for o in out:
            o["machine_copy_bandwidth_gb_s"] = memory_bandwidth_gb_s()
    print(json.dumps(out[0] if len(out) == 1 else out))
    return 0
