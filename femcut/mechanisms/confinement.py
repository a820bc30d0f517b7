"""Confinement: a confining pressure on the specimen's lateral faces, as a traction boundary condition.

The pressure p (`confining_stress`, compression positive) acts on the four lateral faces of the box
specimens (x = 0, x = max, y = min, y = max) of `run_indentation` and `run_linear_cut`, and on the
curved surface (and, as in a triaxial cell, the top platen) of the virtual triaxial test. It becomes
constant nodal forces: each boundary triangle of area A and outward normal n gives -p A n / 3 to each of
its three vertices (the consistent load of a constant traction on a linear triangle, so a homogeneous
specimen under it takes the exact homogeneous stress). The forces are computed once on the undeformed
mesh (small strains) and stay on a node while it belongs to a live element; the fixed base takes the part
that falls on its prescribed nodes.

The pressure is applied before the pick touches: `preload` ramps it up over `RAMP_TRANSITS` P-wave
transits of the specimen's largest dimension with strong local damping, holds it for `HOLD_TRANSITS`,
then the damping of the run is restored and the run starts from that pre-stressed state (its clock and
pick travel from zero, so the pick's own velocity ramp is unchanged).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._validate import check_range

RAMP_TRANSITS = 12.0     # smooth ramp: the dynamic overshoot of a ramp over many transits is small
HOLD_TRANSITS = 6.0      # then held, damped, until the specimen is at rest under it
PRELOAD_DAMPING = 0.7    # Cundall local damping during the preload (the virtual tests' value)
PRELOAD_CHUNKS = 40      # the ramp is applied in this many equal load steps (one compiled call each)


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
    from ..explicit import ACC_T, ACC_TRAVEL   # late import: explicit imports the joints kernel from here
    sim.acc[ACC_T] = 0.0
    sim.acc[ACC_TRAVEL] = 0.0
    return {"preload_steps": int(sim.steps - steps0), "preload_kinetic_energy_j": ke,
            "confining_force_n": float(np.abs(forces).sum(axis=0).max())}
