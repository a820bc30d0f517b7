"""Confinement: a confining pressure on the specimen's lateral faces, as a traction boundary condition.

The pressure p (`confining_stress`, compression positive) acts on the four lateral faces of the box
specimens (x = 0, x = max, y = min, y = max) of `run_indentation` and `run_linear_cut`, and on the
curved surface (and, as in a triaxial cell, the top platen) of the virtual triaxial test. It becomes
constant nodal forces: each boundary triangle of area A and outward normal n gives -p A n / 3 to each of
its three vertices (the consistent load of a constant traction on a linear triangle, so a homogeneous
specimen under it takes the exact homogeneous stress). The forces are computed once on the undeformed
mesh (small strains) and stay on a node while it belongs to a live element; the fixed base takes the part
that falls on its prescribed nodes.

The pressure is applied before the pick touches, in one of two ways:
- `preload_static` (box specimens without joints, whose fixed base removes every rigid motion): the
  linear-elastic equilibrium K u = f is solved once by Jacobi-preconditioned conjugate gradients, K u
  computed matrix-free by the kernels' own element routine, so that the explicit step starts in
  equilibrium to the solver's tolerance; then a damped
  hold of one transit at a time confirms it and lets any element the elastic state overloads (where the
  fixed base meets the pressed sides) damage and settle, until a transit adds less than `DAMAGE_SETTLED`
  of it (at most `HOLD_TRANSITS`). The kinetic energy at its end and the damaged elements are reported.
- `preload` (jointed specimens, whose joint elements are not linear, and the triaxial cylinder, held
  only at one base node): the pressure is ramped up over `RAMP_TRANSITS` P-wave transits of the
  specimen's largest dimension with strong local damping and held for `HOLD_TRANSITS`.
Either way the damping of the run is then restored and the run starts from that pre-stressed state (its
clock and pick travel from zero, so the pick's own velocity ramp is unchanged). The static path costs a
sparse solve instead of about 18 transits of explicit steps, which was 30 % of a coarse indentation.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ._validate import check_range

RAMP_TRANSITS = 12.0     # smooth ramp: the dynamic overshoot of a ramp over many transits is small
HOLD_TRANSITS = 6.0      # then held, damped, until the specimen is at rest under it
PRELOAD_DAMPING = 0.7    # Cundall local damping during the preload (the virtual tests' value)
PRELOAD_CHUNKS = 40      # the ramp is applied in this many equal load steps (one compiled call each)
STATIC_HOLD_TRANSITS = 1.0   # after the static solve: the explicit step's check that it is in equilibrium
STATIC_RTOL = 1e-7       # relative residual of the static solve (the hold then settles what is left)
DAMAGE_SETTLED = 0.01    # the static path's hold ends when a transit adds less than this fraction of damage


@dataclasses.dataclass(frozen=True)
class Confinement:
    confining_stress: float             # Pa, compression positive

    def __post_init__(self):
        check_range("Confinement", "confining_stress", self.confining_stress, 0.0, 1e9)

    def box_forces(self, points: np.ndarray, conn: np.ndarray) -> np.ndarray:
        """Nodal forces of the pressure on the four lateral faces (normals +-x, +-y) of a box mesh."""
        tri, normal, area, _ = boundary_faces(points, conn)
        lateral = (np.abs(normal[:, 0]) > 0.999) | (np.abs(normal[:, 1]) > 0.999)
        return pressure_forces(points.shape[0], tri[lateral], normal[lateral], area[lateral],
                               float(self.confining_stress))


def cylinder_forces(points: np.ndarray, conn: np.ndarray, pressure: float, height: float, *, top=True):
    """Nodal forces of a pressure on the curved surface (and the top face z = height if `top`) of a
    cylinder of axis z whose base is at z = 0. Returns (forces (Nn, 3), area of the top face)."""
    tri, normal, area, centroid = boundary_faces(points, conn)
    curved = np.abs(normal[:, 2]) < 1e-6
    on_top = (normal[:, 2] > 0.999) & (centroid[:, 2] > height - 1e-9)
    sel = curved | on_top if top else curved
    return pressure_forces(points.shape[0], tri[sel], normal[sel], area[sel], pressure), float(area[on_top].sum())


def boundary_faces(points: np.ndarray, conn: np.ndarray):
    """Boundary triangles of a tet mesh: vertex indices (F, 3), unit outward normals, areas, centroids."""
    local = np.array([[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]])
    faces = conn[:, local].reshape(-1, 3)                      # 4 per element, face j opposite vertex j
    opposite = conn[:, [0, 1, 2, 3]].reshape(-1)
    key = np.sort(faces, axis=1)
    _, idx, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    once = idx[counts == 1]
    tri, opp = faces[once], opposite[once]
    p0, p1, p2 = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    cr = np.cross(p1 - p0, p2 - p0)
    area = 0.5 * np.linalg.norm(cr, axis=1)
    normal = cr / (2.0 * area[:, None])
    centroid = (p0 + p1 + p2) / 3.0
    inward = np.einsum("ij,ij->i", normal, points[opp] - centroid) > 0.0
    normal[inward] *= -1.0
    return tri, normal, area, centroid


def pressure_forces(n_nodes, tri, normal, area, pressure) -> np.ndarray:
    f = np.zeros((n_nodes, 3))
    share = (-pressure * area / 3.0)[:, None] * normal
    for j in range(3):
        np.add.at(f, tri[:, j], share)
    return f


def stiffness_diagonal(disc, lam: float, mu: float) -> np.ndarray:
    """The diagonal of the P1 small-strain stiffness (Nn, 3): K_ai,ai = V (lam + mu) (dN_a/dx_i)^2
    + V mu |grad N_a|^2, summed over the elements (the Jacobi preconditioner of the static preload)."""
    g, vol = disc.grad, disc.vol
    g2 = g * g
    per = vol[:, None, None] * ((lam + mu) * g2 + mu * g2.sum(axis=2, keepdims=True))
    out = np.zeros((disc.points.shape[0], 3))
    np.add.at(out, disc.conn, per)
    return out


def preload_static(sim, forces: np.ndarray, length: float) -> dict | None:
    """Solve the confined elastic state and start `sim` from it; None (sim untouched) if there is a
    prescribed motion or the solve does not converge, and the caller ramps instead."""
    from scipy.sparse.linalg import LinearOperator, cg
    from ..explicit import elastic_matvec
    from ..material import P_LAMBDA, P_MU
    t0 = time.perf_counter()
    d = sim.disc
    lam, mu = float(sim.prm[P_LAMBDA]), float(sim.prm[P_MU])
    fixed = sim.presc.reshape(-1) != 0
    if np.any(sim.vpresc.reshape(-1)[fixed] != 0.0):
        return None                                          # a prescribed motion: not a static problem
    free = np.nonzero(~fixed)[0]
    full = np.zeros(sim.u.size)
    out = np.zeros_like(sim.u)

    def k_free(x):                                           # K restricted to the free dofs, matrix-free
        full[free] = x
        elastic_matvec(full.reshape(-1, 3), d.kconn, d.kgrad, d.vol, lam, mu, out)
        return out.reshape(-1)[free].copy()
    op = LinearOperator((free.size, free.size), matvec=k_free, dtype=float)
    inv_diag = 1.0 / stiffness_diagonal(d, lam, mu).reshape(-1)[free]
    jacobi = LinearOperator((free.size, free.size), matvec=lambda r: inv_diag * r, dtype=float)
    f = forces.reshape(-1)[free]
    x, info = cg(op, f, rtol=STATIC_RTOL, maxiter=10 * free.size, M=jacobi)
    residual = float(np.linalg.norm(k_free(x) - f) / max(np.linalg.norm(f), 1e-300)) if info == 0 else math.inf
    solve_s = time.perf_counter() - t0
    if not (residual <= 10 * STATIC_RTOL and np.all(np.isfinite(x))):
        return None
    u = np.zeros(sim.u.size)
    u[free] = x
    sim.u[:] = u.reshape(-1, 3)
    sim.v[:] = 0.0
    damping, pick_on = sim.damping, sim.pick_on
    sim.damping, sim.pick_on = PRELOAD_DAMPING, False
    pick_v = sim.pick_v.copy()
    sim.pick_v[:] = 0.0
    sim.set_external_forces(forces)
    transit = max(1, int(math.ceil(STATIC_HOLD_TRANSITS * length / sim.wave_speed / sim.stable_dt())))
    steps0 = sim.steps
    # The elastic state can exceed the strength where the fixed base meets the pressed sides (the box's
    # base corners, far from the pick): those elements damage in the first transit, and the hold goes on,
    # a transit at a time, until a transit adds less than DAMAGE_SETTLED of it (at most HOLD_TRANSITS).
    damage = 0.0
    for _ in range(int(HOLD_TRANSITS)):
        sim.run_chunk(transit, transit)
        now = float(sim.dmt.sum() + sim.dmc.sum())
        if now <= damage * (1.0 + DAMAGE_SETTLED):
            break
        damage = now
    ke = 0.5 * float(np.sum(sim.mass[:, None] * sim.v ** 2))
    sim.damping, sim.pick_on = damping, pick_on
    sim.pick_v[:] = pick_v
    _restart_clock(sim)
    return {"preload": "static", "preload_steps": int(sim.steps - steps0), "preload_kinetic_energy_j": ke,
            "preload_residual": residual, "preload_solve_s": solve_s,
            "preload_damaged_elements": int(np.count_nonzero((sim.dmt > 0) | (sim.dmc > 0))),
            "confining_force_n": float(np.abs(forces).sum(axis=0).max())}


def _restart_clock(sim):
    from ..explicit import ACC_T, ACC_TRAVEL   # late import: explicit imports the joints kernel from here
    sim.acc[ACC_T] = 0.0
    sim.acc[ACC_TRAVEL] = 0.0


def preload(sim, forces: np.ndarray, length: float) -> dict:
    """Ramp the nodal forces up on `sim` (pick contact off), hold them, and hand back the state.

    `length` is the specimen's largest dimension (sets the transit time). The simulation keeps the full
    forces afterwards; its clock and travel restart at zero and its damping is restored."""
    transit = length / sim.wave_speed
    dt = sim.stable_dt()
    ramp_steps = max(1, int(math.ceil(RAMP_TRANSITS * transit / dt / PRELOAD_CHUNKS)))
    hold_steps = max(1, int(math.ceil(HOLD_TRANSITS * transit / dt)))
    damping, pick_on = sim.damping, sim.pick_on
    sim.damping, sim.pick_on = PRELOAD_DAMPING, False
    pick_v = sim.pick_v.copy()
    sim.pick_v[:] = 0.0
    steps0 = sim.steps
    for k in range(1, PRELOAD_CHUNKS + 1):
        s = k / PRELOAD_CHUNKS
        sim.set_external_forces(forces * (0.5 - 0.5 * math.cos(math.pi * s)))   # smooth ramp 0 -> 1
        sim.run_chunk(ramp_steps, ramp_steps)
    sim.set_external_forces(forces)
    sim.run_chunk(hold_steps, hold_steps)
    ke = 0.5 * float(np.sum(sim.mass[:, None] * sim.v ** 2))
    sim.damping, sim.pick_on = damping, pick_on
    sim.pick_v[:] = pick_v
    _restart_clock(sim)
    return {"preload": "ramp", "preload_steps": int(sim.steps - steps0), "preload_kinetic_energy_j": ke,
            "confining_force_n": float(np.abs(forces).sum(axis=0).max())}
