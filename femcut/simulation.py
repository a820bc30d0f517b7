"""The state of one explicit simulation and the Python loop over compiled chunks.

A `Simulation` owns the flat arrays (nodal u, v, mass; element damage histories, alive flags), the
boundary conditions (prescribed nodal velocities, a node group whose reaction is recorded), and the pick.
`run_chunk` calls the compiled `advance` for a few hundred to a few thousand steps; between chunks the
Python side re-selects contact candidates, recomputes the stable time step from the live elements, finds
fragments, and can checkpoint.
"""
from __future__ import annotations

import numba
import numpy as np

from . import debris as debris_
from . import explicit as ex
from .contact import N_PICK, candidate_nodes, penalty_energy, pick_vector
from .discretise import Discretisation
from .fragments import fragment_labels
from .heterogeneity import strength_factors
from .material import P_J_COH, P_J_TAN, Material
from .mechanisms.joints import JOINT_OPEN

STATE_ARRAYS = ("u", "v", "kt", "kc", "dmt", "dmc", "alive", "cause", "crack", "node_live", "pk", "acc",
                "fragment_id")


class Simulation:
    def __init__(self, disc: Discretisation, material: Material, *, elastic=False, mass_scaling=1.0,
                 damping=0.0, dt_safety=0.7, min_altitude=None, seed=0):
        """seed: the draw of the elements' strength factors when the material is heterogeneous
        (Material.strength_cov, heterogeneity.py).

        min_altitude: selective mass scaling. An element of smaller altitude a gets its density times
        (min_altitude / a)^2, so that its own stable step is that of an element of altitude min_altitude (a
        refined zone under the tip keeps the time step of the mesh around it). The mass added is the refined
        elements' own mass times that factor, small where the elements are small."""
        self.disc, self.material, self.elastic = disc, material, elastic
        nn, ne = disc.n_nodes, disc.n_elements
        self.x_ref = disc.points
        self.dt_altitude = disc.altitude
        if min_altitude is None:
            self.mass = disc.volume_mass * material.density * mass_scaling
        else:
            factor = np.maximum(min_altitude / disc.altitude, 1.0) ** 2
            # P1 tets: the row-sum lumped mass gives each vertex a quarter of the element's mass
            share = np.repeat(0.25 * disc.vol * factor, 4)
            self.mass = np.bincount(disc.conn.ravel(), weights=share, minlength=nn) * material.density * mass_scaling
            self.dt_altitude = np.maximum(disc.altitude, min_altitude)
        self.inv_mass = 1.0 / self.mass
        self.mass_scaling, self.damping, self.dt_safety = mass_scaling, damping, dt_safety
        self.prm = material.kernel_params(elastic)
        self.u = np.zeros((nn, 3))
        self.v = np.zeros((nn, 3))
        # each element's crack band and strength factor, read together by the damage update
        self.strength = strength_factors(0.0 if elastic else material.strength_cov, disc.vol, seed)
        self.eprop = np.ascontiguousarray(np.column_stack((disc.band, self.strength)))
        # damage onsets: an element's history starts at its own strength (exact for a factor of 1)
        self.kt = np.full(ne, material.tensile_strength / material.young) * self.strength
        self.kc = np.full(ne, material.compressive_strength / material.young) * self.strength
        self.dmt = np.zeros(ne)
        self.dmc = np.zeros(ne)
        self.alive = np.ones(ne, np.int8)
        self.cause = np.zeros(ne, np.int8)
        self.crack = np.zeros(ne, np.int8)
        self.fragment_id = np.full(ne, -1, np.int64)
        self.node_live = np.bincount(disc.conn.ravel(), minlength=nn).astype(np.int32)
        self.presc = np.zeros((nn, 3), np.int8)
        self.vpresc = np.zeros((nn, 3))
        self.fidx = np.zeros(0, np.int64)  # nodes with a constant external force (confinement) ...
        self.fval = np.zeros((0, 3))       # ... and that force
        self.jn = np.zeros((ne, 4))        # per-element joint normals and flag (joints; mechanisms/joints.py)
        self.jlist = np.zeros(0, np.int64)  # the joint elements
        self.group = np.zeros(0, np.int64)
        self.anchor = np.zeros(0, np.int64)  # nodes of the fixed base: fragments are what loses them
        self.ramp_time = 0.0
        self.pk = np.zeros(N_PICK)
        self.pick_v = np.zeros(3)
        self.pick_on = False
        self.kpen = np.zeros(nn)
        self.cand = np.zeros(0, np.int64)
        self.cslot = np.full(nn, -1, np.int32)  # node -> its row in the chunk's candidate list, or -1
        self._emin = disc.kconn.min(axis=1)
        self._emax = disc.kconn.max(axis=1)
        self.buf = np.zeros((max(1, numba.get_num_threads()), nn, 3))
        self.res = np.zeros((nn, 3))
        self.acc = np.zeros(ex.N_ACC)
        self.fragment_volume = 0.0
        self.chip_volume = 0.0         # the part of fragment_volume in pieces of at least min_chip_volume
        self.min_chip_volume = 0.0     # smaller detached pieces are debris (crushed grains), not chips
        self.fragments_through = "nodes"  # what joins two elements of one piece (fragments.py)
        self.debris_friction = -1.0       # eroded rock: deleted (< 0), or kept as debris (debris.py)
        self.radius = np.zeros(0)
        self.pairs = np.zeros((0, 2), np.int64)
        self.rest = np.zeros(0)             # each pair's rest overlap and tangential displacement
        self.shear = np.zeros((0, 3))       # (debris.debris_contact)
        self.steps = 0

    # --- set-up ------------------------------------------------------------------------------------
    def prescribe(self, nodes, dof, velocity=0.0):
        self.presc[nodes, dof] = 1
        self.vpresc[nodes, dof] = velocity

    def set_external_forces(self, forces):
        """Constant nodal forces (Nn, 3) added to every step's residual (a node of no live element takes none)."""
        f = np.asarray(forces, dtype=float).reshape(self.disc.n_nodes, 3)
        self.fidx = np.nonzero(np.any(f != 0.0, axis=1))[0].astype(np.int64)
        self.fval = np.ascontiguousarray(f[self.fidx])

    def set_joints(self, jn, tan_phi, cohesion):
        """Per-element joint normals (Ne, 4; see mechanisms/joints.py) and the joints' friction and cohesion."""
        self.jn = np.ascontiguousarray(jn, dtype=float).reshape(self.disc.n_elements, 4)
        self.jlist = np.nonzero(self.jn[:, 3] != 0.0)[0].astype(np.int64)
        self.prm[P_J_TAN] = tan_phi
        self.prm[P_J_COH] = cohesion

    def set_pick(self, pick, centre, axis, velocity, penalty_scale=0.8, flat=-np.inf):
        self.pk = pick_vector(centre, axis, pick.tip_angle_deg, pick.tip_radius, pick.friction, velocity, flat)
        self.pick_v = np.asarray(velocity, float)
        self.pick_on = True
        # Penalty stiffness per node = scale x m / dt^2: as stiff as the explicit step allows (a lone
        # node-spring of scale 0.8 has omega dt = 0.9, well inside the limit 2, which leaves room for the
        # element stiffness on the same node). It is of the order of the local element stiffness, so the
        # penetration is of the order of the local deformation: the contact must spread over several nodes.
        self.kpen = penalty_scale * self.mass / self.stable_dt() ** 2

    def set_debris(self, friction):
        """Keep eroded rock as free masses with this grain friction coefficient (None: deleted; debris.py)."""
        if friction is None:
            self.debris_friction = -1.0
            return
        self.debris_friction = float(friction)
        self.radius = debris_.node_radius(self.x_ref, self.disc.conn)

    # --- stepping ----------------------------------------------------------------------------------
    @property
    def wave_speed(self) -> float:
        return self.material.p_wave_speed / np.sqrt(self.mass_scaling)

    def stable_dt(self) -> float:
        """dt_safety x smallest live altitude / cp. A Lanczos estimate of the largest eigenfrequency of the
        lumped-mass tensor-grid meshes gives dt_crit = 2 / omega_max = 0.98-1.0 x altitude / cp; 0.7 leaves
        room for the contact penalty on the same nodes (sqrt(1.4^2 + 0.8) = 1.66 < 2)."""
        live = self.alive == 1
        h = self.dt_altitude[live].min() if live.any() else self.dt_altitude.min()
        return self.dt_safety * h / self.wave_speed

    def run_chunk(self, n_steps: int, sample_every: int) -> np.ndarray:
        dt = self.stable_dt()
        if self.pick_on:
            reach = np.linalg.norm(self.pick_v) * dt * n_steps + 2.0 * self.disc.band.min() + 1e-4
            self.cslot[self.cand] = -1
            self.cand = candidate_nodes(self.x_ref, self.u, self.node_live, self.pk, reach)
            self.pairs, self.rest, self.shear = self._debris_pairs(dt, n_steps)
            if self.pairs.size:  # the pairs' forces go through the contact force array: their nodes are candidates
                self.cand = np.union1d(self.cand, self.pairs.ravel()).astype(np.int64)
            self.cslot[self.cand] = np.arange(self.cand.size, dtype=np.int32)
        samples = np.zeros((n_steps // sample_every + 1, ex.N_S))
        d = self.disc
        buf = self._buffers()
        elo, nlo, nhi, bfirst, bend = self._blocks(buf.shape[0])
        jblk = (np.searchsorted(elo.astype(np.int64), self.jlist, side="right") - 1).astype(np.int64)
        # chunk size 1: the parallel loops (element blocks, node chunks) are handed out one item at a time
        # (set here, not in the kernels: numba cannot cache a function that calls set_parallel_chunksize)
        with numba.parallel_chunksize(1):
            rows = ex.advance(n_steps, sample_every, dt, self.ramp_time, self.x_ref, self.u, self.v, self.mass,
                              self.inv_mass, d.kconn, d.kgrad, d.vol, (self.eprop, self.jlist, jblk, self.jn), self.prm,
                              self.kt, self.kc, self.dmt, self.dmc, self.alive, self.cause, self.crack,
                              self.node_live, (self.presc, self.vpresc, self.fidx, self.fval), self.group, self.damping, self.pk, self.pick_v, self.cand, self.cslot,
                              self.kpen, buf, elo, nlo, nhi, bfirst, bend, self.res, samples, self.acc,
                              (self.pairs, self.rest, self.shear, self.radius, self.debris_friction))
        self.steps += n_steps
        self.dt = dt
        return samples[:rows]

    def _debris_pairs(self, dt, n_steps):
        """The debris pairs for the next chunk: within a margin of touching that covers what the fastest
        debris node can close in the chunk, at least a fifth of the smallest radius, at most the largest
        debris radius (a faster node is in flight, and misses the contacts it would reach). Capped at the
        largest live radius instead, one fast debris node in the 0.25 mm tip zone set a margin of the coarse
        mesh's few mm, and the search found millions of pairs (a coarse indentation of b ran 20 min at 3.7 GB
        in it without finishing)."""
        on = self.node_live >= debris_.DEBRIS
        if self.debris_friction < 0.0 or not on.any():
            return debris_.no_pairs()
        r = self.radius[self.node_live > 0]
        closing = 2.0 * float(np.sqrt((self.v[on] ** 2).sum(axis=1)).max()) * dt * n_steps
        margin = min(max(closing, 0.2 * r.min()), self.radius[on].max())
        return debris_.pairs(self.x_ref + self.u, self.node_live, self.radius, margin,
                             (self.pairs, self.rest, self.shear))

    # Elements are split into N_BLOCKS blocks, whatever the thread count, handed out dynamically (chunk
    # size 1):
    # - each block sums its elements' forces into its own copy of the nodal array, so the block partition
    #   sets the order of the floating-point sums. With the partition tied to the thread count, a jointed
    #   smoke UCS gave 1.117 x Jaeger on 1 thread and 1.165 on 2 (symmetric joint elements break their ties
    #   by round-off); with a fixed partition the result is the same to the last bit on 1 to N_BLOCKS
    #   threads, so a batch worker on 1 thread and `rockcut run` on all cores agree.
    # - on a machine shared with other jobs, a descheduled thread holds up only its current block (with
    #   one block per thread, two threads ran 5x slower than one under a load of 15).
    # - 16 blocks on 1 thread cost 2.5 % more per step than 1 block (97,200 tets, coarse indentation).
    N_BLOCKS = 16

    def _buffers(self):
        t = max(1, numba.get_num_threads())
        n = max(self.N_BLOCKS, t)          # more threads than blocks: one block each (the sums then differ)
        if self.buf.shape[0] != n:
            self.buf = np.zeros((n, self.disc.n_nodes, 3))
        return self.buf

    # A damaged (or loading) element takes the eigenvalue path: several times the cost of an elastic one.
    # Weights for splitting the elements into blocks; only the balance depends on them, not the result.
    BLOCK_WEIGHT_DAMAGED = 5.0
    BLOCK_WEIGHT_DEAD = 0.05

    def _blocks(self, n_blocks):
        """Element ranges elo[b]:elo[b+1] of about equal estimated cost, the node range nlo[b]:nhi[b] that
        each touches, and per node the blocks bfirst[n]:bend[n] that may cover it (re-balanced every chunk
        as damage spreads). Elements are sorted by lowest node (`discretise`), so nlo is nondecreasing."""
        ne, nn = self.disc.n_elements, self.disc.n_nodes
        if n_blocks == 1:
            return (np.array([0, ne], np.uint64), np.array([0], np.int64), np.array([nn], np.int64),
                    np.zeros(nn, np.int32), np.ones(nn, np.int32))
        live = self.alive == 1
        w = np.where(live, 1.0, self.BLOCK_WEIGHT_DEAD)
        if not self.elastic:
            w += self.BLOCK_WEIGHT_DAMAGED * (live & ((self.dmt > 0.0) | (self.dmc > 0.0)))
        cum = np.cumsum(w)
        cuts = np.searchsorted(cum, cum[-1] * np.arange(1, n_blocks) / n_blocks)
        elo = np.concatenate([[0], cuts, [ne]]).astype(np.uint64)  # unsigned: see element_forces
        nlo = np.zeros(n_blocks, np.int64)
        nhi = np.zeros(n_blocks, np.int64)
        for b in range(n_blocks):
            lo, hi = int(elo[b]), int(elo[b + 1])
            if hi > lo:
                nlo[b] = self._emin[lo:hi].min()
                nhi[b] = self._emax[lo:hi].max() + 1
        nodes = np.arange(nn)
        # blocks b with nlo[b] <= n are b < bend; blocks with nhi[b] > n are among b >= bfirst (running max)
        bend = np.searchsorted(np.maximum.accumulate(nlo), nodes, side="right").astype(np.int32)
        bfirst = np.searchsorted(np.maximum.accumulate(nhi), nodes, side="right").astype(np.int32)
        return elo, nlo, nhi, bfirst, bend

    def detach_fragments(self) -> float:
        """Live elements cut off from the anchor nodes become fragments: counted as cut, then removed.

        An element whose tensile damage has passed `crack_damage` is a crack (it keeps under a tenth of its
        tensile stiffness): it holds nothing together, so a piece ringed by such elements is a fragment. So
        does an open joint element that gapes: see `open_joints`.
        """
        if self.anchor.size == 0:
            return 0.0
        frag = fragment_labels(self.disc.conn, self.alive, self.anchor, self.disc.n_nodes,
                               cracked=(self.dmt >= self.material.crack_damage) | self.open_joints(),
                               through=self.fragments_through)
        new = frag >= 0
        if new.any():
            debris = self.node_live >= debris_.DEBRIS
            base = self.fragment_id.max() + 1
            self.fragment_id[new] = frag[new] + base
            self.alive[new] = 0
            self.cause[new] = 4
            piece_volumes = self._volumes_by_piece(frag[new], new)
            self.fragment_volume += float(piece_volumes.sum())
            self.chip_volume += float(piece_volumes[piece_volumes >= self.min_chip_volume].sum())
            self.node_live[:] = np.bincount(self.disc.conn[self.alive == 1].ravel(),
                                            minlength=self.disc.n_nodes)
            self.node_live[debris] = debris_.DEBRIS
        return self.fragment_volume

    def piece_volumes(self) -> np.ndarray:
        """Volume of each detached piece so far (m3; the elements crushed in place before it left are in the
        cut volume already and not counted again), from `fragment_id`, which the checkpoint keeps."""
        gone = self.fragment_id >= 0
        if not gone.any():
            return np.zeros(0)
        v = self._volumes_by_piece(self.fragment_id[gone], gone)
        return v[np.bincount(self.fragment_id[gone]) > 0]

    def _volumes_by_piece(self, piece, elements):
        """Volume per piece index of the given elements (a mask); elements crushed in place are in the cut
        volume already (explicit.COUNTED) and count nothing here, so that no volume is counted twice."""
        counted = (self.crack[elements] & ex.COUNTED) != 0
        return np.bincount(piece, weights=np.where(counted, 0.0, self.disc.vol[elements]))

    def open_joints(self) -> np.ndarray:
        """Joint elements that are open and gape: their strain across the plane, n . eps . n, has passed the
        strain at which a tensile crack of the rock in the same element is through (the crack band's
        e_f = G_f / (f_t h) + e0 / 2). An open joint carries nothing, but one that has just opened under a
        passing wave would cut the rock above a horizontal joint off the base at every fragment search;
        the rock's own cracks are counted at the same stage of opening."""
        out = np.zeros(self.disc.n_elements, bool)
        if self.jlist.size == 0:
            return out
        e = self.jlist[(self.crack[self.jlist] & JOINT_OPEN) != 0]
        if e.size == 0:
            return out
        d, m = self.disc, self.material
        h = np.einsum("kai,kaj->kij", self.u[d.conn[e]], d.grad[e])      # grad u
        n = self.jn[e, :3]
        e_nn = np.einsum("ki,kij,kj->k", n, h, n)
        ft = m.tensile_strength * self.strength[e]
        e0 = ft / m.young
        e_f = np.maximum(m.fracture_energy / (ft * d.band[e]) + 0.5 * e0, 1.05 * e0)
        out[e[e_nn >= e_f]] = True
        return out

    # --- bookkeeping -------------------------------------------------------------------------------
    @property
    def cut_volume(self) -> float:
        return float(self.acc[ex.ACC_ERODED_VOL]) + self.fragment_volume

    def energies(self) -> dict:
        d = self.disc
        ke = 0.5 * float(np.sum(self.mass[:, None] * self.v ** 2))
        stored = float(ex.stored_energy(self.u, d.conn, d.grad, d.vol, self.prm, self.dmt, self.dmc, self.alive))
        pen = float(penalty_energy(self.cand, self.x_ref, self.u, self.node_live, self.kpen, self.pk)) \
            if self.pick_on and self.cand.size else 0.0
        if self.pairs.size:
            pen += debris_.spring_energy(self.pairs, self.rest, self.shear, self.radius, self.x_ref + self.u, self.mass, self.dt)
        return {"work_pick": float(self.acc[ex.ACC_W_PICK]), "work_supports": float(self.acc[ex.ACC_W_BC]),
                "kinetic": ke, "stored": stored, "penalty": pen, "damping": float(self.acc[ex.ACC_D_DAMP]),
                "friction": float(self.acc[ex.ACC_D_FRIC])}

    def _numbering(self) -> np.ndarray:
        """Fingerprint of the node and element numbering: the state arrays only mean something with it
        (a checkpoint from before the renumbering in `discretise` would load silently scrambled)."""
        c = self.disc.kconn.astype(np.int64)
        w = np.arange(1, c.shape[0] + 1, dtype=np.int64)
        return np.array([c.shape[0], int(np.sum(c[:, 0] * w % 1000003)), int(np.sum(c[:, 3] * (w % 997)))])

    def state(self) -> dict:
        out = {k: getattr(self, k) for k in STATE_ARRAYS}
        out["fragment_volume"] = np.array(self.fragment_volume)
        out["chip_volume"] = np.array(self.chip_volume)
        out["steps"] = np.array(self.steps)
        if self.debris_friction >= 0.0:
            out["debris_pairs"], out["debris_rest"], out["debris_shear"] = self.pairs, self.rest, self.shear
        out["numbering"] = self._numbering()
        return out

    def load_state(self, st: dict):
        if "numbering" not in st or not np.array_equal(np.asarray(st["numbering"]), self._numbering()):
            raise ValueError("the saved state was written for another node/element numbering of this mesh "
                             "(an older femcut); start the run again without resume")
        for k in STATE_ARRAYS:
            getattr(self, k)[...] = st[k]
        self.fragment_volume = float(st["fragment_volume"])
        self.chip_volume = float(st["chip_volume"])
        self.steps = int(st["steps"])
        if self.debris_friction >= 0.0 and "debris_pairs" in st:
            self.pairs = np.array(st["debris_pairs"], np.int64).reshape(-1, 2)
            self.rest = np.array(st["debris_rest"], float)
            self.shear = np.array(st["debris_shear"], float).reshape(-1, 3)
