"""Confinement: a pressure on the specimen's four lateral faces, held while the pick (or the axial
platens of a virtual triaxial test) loads.

Physics (docs/mechanisms.md): boundary-particle pressure. Each lateral face (outward normal +-x,
+-y of the specimen frame) is ray-cast on a grid of cells finer than the smallest particle: every
cell belongs to the particle whose surface is outermost along the face normal there, so each outer
particle gets force = p x its exposed projected area, pushing inwards along the face normal, and the
forces of a face add up to p x the face's projected area exactly. The forces are external loads on
free particles (engine fixmode 3: the integrator adds vpresc as a force, and counts its work as
external work), so the compiled loop pays one branch per particle; they are recomputed between
compiled chunks (`update`; every UPDATE_EVERY chunks in the cutting runs, every chunk in the virtual
triaxial), as the surface deforms or grains detach. The pressure is ramped up and
equilibrated before the pick touches (`equilibrate`).

Only the block carries the pressure: in the cutting tests the candidates are the particles still joined to the
fixed base by bonds (`on_block`), re-found at every update. Debris lies outside the specimen's faces, and a ray
that passes above the rock's top surface would otherwise load whatever flies there: in a coarse indentation of
b at 5 MPa, crushed grains with no bond left were pushed at 24-118 m/s, and the neighbour list was rebuilt every
6 steps (1,894 rebuilds over 12,761 steps, against 8 without confinement).

In the cutting tests, the faces that are cuts through a larger specimen (the held layers of a modelled
region) are released and loaded by the same pressure: inside a laterally confined specimen the
horizontal stress is the confining stress, so a cut face carries it too. The fixed base stays fixed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ._check import in_range

FREE, HELD, LOADED = 0, 1, 3       # engine fixmode values
CELL_FRACTION = 0.5                # ray-cast cell size as a fraction of the smallest radius
DEPTH_RADII = 10.0                 # candidates for a face: surface within this many largest radii of it
UPDATE_EVERY = 5                   # compiled chunks between updates of the loaded set in the cutting runs


@dataclass(frozen=True)
class Confinement:
    confining_stress: float        # Pa, compression positive

    def __post_init__(self):
        in_range("Confinement", "confining_stress", self.confining_stress, 0.0, 500e6, unit="Pa")

    # ---- physics -------------------------------------------------------------------------------
    def face_forces(self, pos, rad, active, axes=(0, 1), pressure=None):
        """External force on each particle (n, 3) from the pressure on the lateral faces (normals
        along `axes`, both signs); only particles in `active` are candidates."""
        p = self.confining_stress if pressure is None else pressure
        f = np.zeros((len(rad), 3))
        if p <= 0.0 or not active.any():
            return f
        idx0 = np.nonzero(active)[0]
        cell = CELL_FRACTION * float(rad[idx0].min())
        reach = DEPTH_RADII * float(rad[idx0].max())
        for ax in axes:
            u, w = [c for c in range(3) if c != ax]
            for sign in (1.0, -1.0):
                # only particles near the face can be outermost on a ray (rays that pass deeper through
                # surface pores reach a few grains, carrying ~4 % of the load, all within this depth)
                top = sign * pos[idx0, ax] + rad[idx0]
                idx = idx0[top > top.max() - reach]
                owner, area = _raycast(pos[idx], rad[idx], ax, u, w, sign, cell)
                np.add.at(f[:, ax], idx[owner], -sign * p * area)
        return f

    def update(self, sim, candidates, pressure=None, base=None):
        """Set the loaded particles' external forces (fixmode LOADED, vpresc = force). With `base` (the fixed
        base's mask) only the candidates still on the block are loaded (`on_block`)."""
        if base is not None:
            candidates = candidates & on_block(sim, base)
        f = self.face_forces(sim.pos, sim.rad, candidates & (sim.fixmode != HELD), pressure=pressure)
        loaded = np.any(f != 0.0, axis=1)
        was = sim.fixmode == LOADED
        sim.fixmode[was & ~loaded] = FREE
        sim.vpresc[was & ~loaded] = 0.0
        sim.fixmode[loaded] = LOADED
        sim.vpresc[loaded] = f[loaded]

    def equilibrate(self, sim, candidates, *, transits=5, tol=1e-4, on_chunk=None, base=None):
        """Ramp the pressure from 0 over `transits` elastic wave transits of the specimen, hold it as
        long again, then until the kinetic energy is below `tol` of the work done (at most 4x).
        5 transits: a smoke indentation of layer b at 5 MPa gave F-max 1.389 kN after 5, 1.405 after 20
        and 1.395 after 2 (same chip depth), so 5 is equilibrated to ~1 %; it costs ~16 % of the
        steps of that indentation (1,960 of 12,200)."""
        ext = np.ptp(sim.pos, axis=0).max()
        c = math.sqrt(sim.par[1] / (sim.mass.sum() / (4 / 3 * np.pi * (sim.rad ** 3).sum())))
        steps = max(50, int(ext / c / sim.dt))
        chunk = max(10, steps // 4)
        n_ramp = transits * steps
        done = 0
        while done < n_ramp:
            self.update(sim, candidates, pressure=self.confining_stress * min(1.0, (done + chunk) / n_ramp), base=base)
            sim.run(chunk)
            done += chunk
        for k in range(4 * n_ramp // chunk):
            self.update(sim, candidates, base=base)
            sim.run(chunk)
            done += chunk
            if on_chunk is not None:
                on_chunk()
            work = abs(sim.acc[0] + sim.acc[1])
            if done >= 2 * n_ramp and sim.acc[7] < tol * max(work, 1e-300):
                break
        return done


def on_block(sim, base):
    """Mask of the particles joined to the fixed base (`base`) through bonds that hold: the block. The rest
    (chips, debris, loose grains) is outside the specimen's faces and carries no pressure."""
    from ..fragments import detached_mask
    bi, bj = sim.intact_bonds()
    detached, _ = detached_mask(sim.n, bi, bj, base)
    return ~detached


@njit(cache=True)
def _raycast(pos, rad, ax, u, w, sign, cell):
    """Owner (index into pos) and exposed area of each outer particle of the face with outward
    normal sign * e_ax: on a grid of `cell`-sized cells over the face, each cell goes to the particle
    whose surface reaches farthest along the normal."""
    n = len(rad)
    ulo = np.inf; uhi = -np.inf; wlo = np.inf; whi = -np.inf
    for p in range(n):
        ulo = min(ulo, pos[p, u] - rad[p]); uhi = max(uhi, pos[p, u] + rad[p])
        wlo = min(wlo, pos[p, w] - rad[p]); whi = max(whi, pos[p, w] + rad[p])
    nu = int(math.ceil((uhi - ulo) / cell)); nw = int(math.ceil((whi - wlo) / cell))
    best = np.full((nu, nw), -np.inf)
    who = np.full((nu, nw), -1, np.int64)
    for p in range(n):
        r = rad[p]
        h = sign * pos[p, ax]
        iu0 = max(0, int((pos[p, u] - r - ulo) / cell)); iu1 = min(nu - 1, int((pos[p, u] + r - ulo) / cell))
        iw0 = max(0, int((pos[p, w] - r - wlo) / cell)); iw1 = min(nw - 1, int((pos[p, w] + r - wlo) / cell))
        for a in range(iu0, iu1 + 1):
            du = ulo + (a + 0.5) * cell - pos[p, u]
            for b in range(iw0, iw1 + 1):
                dw = wlo + (b + 0.5) * cell - pos[p, w]
                q = r * r - du * du - dw * dw
                if q >= 0.0:
                    top = h + math.sqrt(q)
                    if top > best[a, b]:
                        best[a, b] = top
                        who[a, b] = p
    # cells no particle covers (pores seen through to nothing, the corners of the bounding box)
    # carry no load
    count = np.zeros(n)
    for a in range(nu):
        for b in range(nw):
            if who[a, b] >= 0:
                count[who[a, b]] += 1.0
    k = 0
    for p in range(n):
        if count[p] > 0:
            k += 1
    owner = np.empty(k, np.int64); area = np.empty(k)
    k = 0
    for p in range(n):
        if count[p] > 0:
            owner[k] = p; area[k] = count[p] * cell * cell
            k += 1
    return owner, area
