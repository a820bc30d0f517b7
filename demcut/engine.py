"""The simulation state (flat numpy arrays) and the compiled multi-step loop.

`Simulation` owns particles, the interaction list (bonds first, then neighbour-list contacts),
walls and energy accounts. `Simulation.run(n)` calls the compiled `advance` loop, which runs up to n
steps and returns early only when some particle has moved half the Verlet skin (then Python rebuilds
the contact list and calls it again).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import laws, timestep
from .mechanisms import flat_joint, rolling, softening
from .timestep import DT_SAFETY
from .laws import (interaction_forces_serial, interaction_forces_parallel, interaction_energy, NPAR,
                   INTACT, BROKEN, CONTACT)
from .walls import wall_forces, wall_energy
from .integrate import integrate_serial, integrate_parallel
from .neighbors import find_pairs, contact_pairs, csr_by_first

# threaded kernels above this many interactions (bonds + contacts)
PARALLEL_MIN_INTERACTIONS = 20_000


@njit(cache=True)
def advance(interaction_forces, integrate, nsteps, step0, dt, par, skin, particles, inter, fbuf, chunks,
            planes, pick_on, pick, acc):
    """Up to nsteps steps. The state comes packed (Simulation.packed()): particles = (pos, vel, angvel, rad,
    mass, inertia, fixmode, vpresc, force_out, pos_build), inter = the interaction arrays (Simulation.INTER),
    planes = (point, normal, velocity, force, force sum), pick = (centre, axis, velocity, geometry, shear
    histories, force, force sum). acc: [work of walls, work of prescribed-particle holders, damping,
    friction, bond-break energy, tensile cracks, shear cracks, kinetic energy (last step)]."""
    pos, vel, angvel, rad, mass, inertia, fixmode, vpresc, force_out, pos_build = particles
    plane_pt, plane_n, plane_v, plane_force, plane_force_sum = planes
    pick_c, pick_a, pick_v, pick_geom, pick_fs, pick_force, pick_force_sum = pick
    alpha = par[laws.DAMP]
    Ec = par[laws.EC]
    kratio = par[laws.KRATIO]
    half2 = (0.5 * skin) ** 2
    done = 0
    for s in range(nsteps):
        step = step0 + s
        nt, ns, fr, eb, dv = interaction_forces(pos, vel, angvel, rad, mass, inter, fbuf, chunks, par, step, dt)
        pw, pfr = wall_forces(pos, vel, angvel, rad, fbuf, plane_pt, plane_n, plane_v, plane_force,
                              pick_on, pick_c, pick_a, pick_v, pick_geom, pick_fs, pick_force,
                              Ec, kratio, dt)
        ke, dmp, prw, maxd2 = integrate(pos, vel, angvel, mass, inertia, fixmode, vpresc, fbuf,
                                        force_out, alpha, dt, pos_build)
        # walls move after the step (their force was evaluated at the start position)
        for q in range(len(plane_pt)):
            for c in range(3):
                plane_pt[q, c] += dt * plane_v[q, c]
                plane_force_sum[q, c] += plane_force[q, c]
        for c in range(3):
            pick_c[c] += dt * pick_v[c]
            pick_force_sum[c] += pick_force[c]
        acc[0] += pw * dt
        acc[1] += prw
        acc[2] += dmp + dv
        acc[3] += fr + pfr
        acc[4] += eb
        acc[5] += nt
        acc[6] += ns
        acc[7] = ke
        done += 1
        if maxd2 > half2:
            break
    return done


ACC_NAMES = ["work_walls", "work_prescribed", "damping", "friction", "bond_break", "cracks_tensile",
             "cracks_shear", "kinetic"]


class Simulation:
    """Bonded-particle model: particles + bonds + contacts + walls. Material parameters are in
    `par` (see laws.py); SI units throughout."""

    def __init__(self, pos, rad, density, par, *, skin_factor=0.3):
        self.pos = np.ascontiguousarray(pos, float).copy()
        self.rad = np.ascontiguousarray(rad, float).copy()
        n = len(rad)
        self.n = n
        self.mass = density * 4.0 / 3.0 * np.pi * self.rad ** 3
        self.inertia = 0.4 * self.mass * self.rad ** 2
        self.vel = np.zeros((n, 3)); self.angvel = np.zeros((n, 3))
        self.fixmode = np.zeros(n, np.int8)
        self.vpresc = np.zeros((n, 3))
        self.force_out = np.zeros((n, 3))
        self.par = np.asarray(par, float).copy()
        assert len(self.par) == NPAR
        self.skin = skin_factor * self.rad.min()
        import numba
        self.threads = numba.get_num_threads()
        self.parallel_min_interactions = PARALLEL_MIN_INTERACTIONS
        self.step = 0
        self.time = 0.0
        self.dt = None
        self.acc = np.zeros(8)
        self.planes(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
        self.pick_on = False
        self.pick_c = np.zeros(3); self.pick_a = np.array([0.0, 0.0, 1.0]); self.pick_v = np.zeros(3)
        self.pick_geom = np.array([math.sin(math.radians(40)), math.cos(math.radians(40)), 0.5e-3, 0.0, 0.0, 0.0])
        self.pick_fs = np.zeros((n, 3)); self.pick_force = np.zeros(3); self.pick_force_sum = np.zeros(3)
        self.nb = 0
        # slab index of each particle between joint planes (mechanisms/joints.py); empty: no joints
        self.joint_slab = np.zeros(0, np.int64)
        self.joint_cohesion = None          # mechanisms/joints.py: the planes' cohesion, shared among pairs in contact
        self.joint_h0 = np.zeros(0)
        self._set_interactions(np.zeros(0, np.int32), np.zeros(0, np.int32))
        self.bptr = np.zeros(n + 1, np.int64); self.bpartner = np.zeros(0, np.int32)
        self.fbuf = None
        self._set_chunks()

    # ---- set-up -------------------------------------------------------------------------------
    def planes(self, pts, normals, vels):
        self.plane_pt = np.ascontiguousarray(pts, float).reshape(-1, 3).copy()
        nn = np.ascontiguousarray(normals, float).reshape(-1, 3)
        self.plane_n = nn / np.linalg.norm(nn, axis=1)[:, None] if len(nn) else nn.copy()
        self.plane_v = np.ascontiguousarray(vels, float).reshape(-1, 3).copy()
        self.plane_force = np.zeros_like(self.plane_pt)
        self.plane_force_sum = np.zeros_like(self.plane_pt)

    def set_pick(self, tip_centre, axis, half_angle_deg, tip_radius, friction, velocity, flat=(0.0, 0.0)):
        """tip_centre: centre of the tip sphere; flat = (s_f, rho_f) of a worn flat (mechanisms/wear.py),
        (0, 0) for none."""
        self.pick_on = True
        self.pick_c = np.asarray(tip_centre, float).copy()
        a = np.asarray(axis, float)
        self.pick_a = a / np.linalg.norm(a)
        al = math.radians(half_angle_deg)
        self.pick_geom = np.array([math.sin(al), math.cos(al), tip_radius, friction, flat[0], flat[1]])
        self.pick_v = np.asarray(velocity, float).copy()

    def _set_interactions(self, ii, jj):
        m = len(ii)
        self.ii = np.ascontiguousarray(ii, np.int32); self.jj = np.ascontiguousarray(jj, np.int32)
        self.kind = np.full(m, CONTACT, np.int8)
        self.d0 = np.zeros(m); self.nprev = np.zeros((m, 3)); self.fs = np.zeros((m, 3))
        self.mb = np.zeros((m, 3)); self.mt = np.zeros(m)
        self.sig_t = np.zeros(m); self.coh = np.zeros(m)
        self.broken_step = np.full(m, -1, np.int64); self.crack_type = np.zeros(m, np.int8)
        self.crack_pos = np.zeros((m, 3))
        # softening of an intact bond past its peak (mechanisms/softening.py), 0 for brittle bonds and contacts
        self.damage = np.zeros(m)
        # flat-joint bonds' frame and bending openings, and their elements' bonded flags (mechanisms/flat_joint.py):
        # one row per bond (the bonds are the list's prefix), none with other bond laws
        self.flat_frame = np.zeros((0, 5)); self.flat_bonded = np.zeros((0, flat_joint.ELEMENTS), np.int8)

    def bond(self, gamma=None, pairs=None, tensile=0.0, cohesion=0.0, scatter=0.0, rng=None, slit_fraction=0.0):
        """Bond every pair closer than gamma (ri + rj) (or the given pairs), stress-free at the
        current positions; per-bond strengths with optional relative scatter; with flat-joint bonds, a share
        slit_fraction of their interfaces left unbonded (mechanisms/flat_joint.py)."""
        if pairs is None:
            bi, bj = find_pairs(self.pos, self.rad, gamma, 0.0)
        else:
            bi, bj = np.asarray(pairs[:, 0], np.int32), np.asarray(pairs[:, 1], np.int32)
        sw = bi > bj
        bi, bj = np.where(sw, bj, bi).astype(np.int32), np.where(sw, bi, bj).astype(np.int32)
        # bonds in particle order (with spatially ordered particles, neighbouring bonds touch
        # neighbouring memory)
        o = np.lexsort((bj, bi))
        bi, bj = np.ascontiguousarray(bi[o]), np.ascontiguousarray(bj[o])
        self._set_interactions(bi, bj)
        self.nb = len(bi)
        self.kind[:] = INTACT
        d = self.pos[bj] - self.pos[bi]
        dist = np.linalg.norm(d, axis=1)
        self.d0 = dist.copy()
        self.nprev = d / dist[:, None]
        f_t = np.ones(self.nb); f_c = np.ones(self.nb)
        if scatter > 0:
            f_t = np.clip(rng.normal(1.0, scatter, self.nb), 0.1, None)
            f_c = np.clip(rng.normal(1.0, scatter, self.nb), 0.1, None)
        self.sig_t = tensile * f_t
        self.coh = cohesion * f_c
        if int(self.par[laws.LAW]) == laws.LAW_FLAT_JOINT:
            self.flat_frame, self.flat_bonded = flat_joint.install(self.nprev[:self.nb], slit_fraction, rng)
            flat_joint.unbond_fully_slit(self)
        self.bptr, self.bpartner, _ = csr_by_first(self.n, self.ii, self.jj)
        self.rebuild()

    def rebuild(self):
        """New contact list (bonded pairs excluded), keeping the bond prefix and carried histories."""
        nb = self.nb
        ci, cj, cfs, cnp, cmb = contact_pairs(self.pos, self.rad, self.skin, self.bptr, self.bpartner,
                                              self.ii[nb:], self.jj[nb:], self.fs[nb:], self.nprev[nb:],
                                              self.mb[nb:])
        mc = len(ci)

        def cat(a, tail):
            return np.ascontiguousarray(np.concatenate([a[:nb], tail]))
        self.ii = cat(self.ii, ci); self.jj = cat(self.jj, cj)
        self.kind = cat(self.kind, np.full(mc, CONTACT, np.int8))
        self.d0 = cat(self.d0, np.zeros(mc)); self.nprev = cat(self.nprev, cnp); self.fs = cat(self.fs, cfs)
        self.mb = cat(self.mb, cmb); self.mt = cat(self.mt, np.zeros(mc))
        self.sig_t = cat(self.sig_t, np.zeros(mc)); self.coh = cat(self.coh, np.zeros(mc))
        self.broken_step = cat(self.broken_step, np.full(mc, -1, np.int64))
        self.crack_type = cat(self.crack_type, np.zeros(mc, np.int8))
        self.crack_pos = cat(self.crack_pos, np.zeros((mc, 3)))
        self.damage = cat(self.damage, np.zeros(mc))
        if len(self.joint_slab):
            from .mechanisms.joints import flag_contacts
            flag_contacts(self, nb)
        self._set_chunks()
        self.pos_build = self.pos.copy()
        self.n_rebuilds = getattr(self, "n_rebuilds", 0) + 1

    def critical_dt(self, safety=DT_SAFETY):
        """safety x a bound on the largest stable step of the packing's stiffness (timestep.py)."""
        return timestep.critical_dt(self, safety)

    # ---- running ------------------------------------------------------------------------------
    # the per-interaction arrays, in the order the kernels unpack them (laws.py)
    INTER = ("ii", "jj", "kind", "d0", "nprev", "fs", "mb", "mt", "sig_t", "coh", "broken_step", "crack_type",
             "crack_pos", "damage", "flat_frame", "flat_bonded")

    def packed(self):
        """The state as the compiled loop takes it: (particles, interactions, planes, pick) tuples."""
        particles = (self.pos, self.vel, self.angvel, self.rad, self.mass, self.inertia, self.fixmode, self.vpresc,
                     self.force_out, self.pos_build)
        inter = tuple(getattr(self, k) for k in self.INTER)
        planes = (self.plane_pt, self.plane_n, self.plane_v, self.plane_force, self.plane_force_sum)
        pick = (self.pick_c, self.pick_a, self.pick_v, self.pick_geom, self.pick_fs, self.pick_force,
                self.pick_force_sum)
        return particles, inter, planes, pick

    def _use_threads(self):
        return self.threads > 1 and len(self.ii) > self.parallel_min_interactions

    def _set_chunks(self):
        """Split bonds and contacts into one contiguous chunk per thread (each with its own force
        buffer); equal counts of each, since a bond costs more than a contact."""
        t = self.threads if self._use_threads() else 1
        nb, m = self.nb, len(self.ii)
        bcut = np.linspace(0, nb, t + 1).round().astype(np.int64)
        ccut = np.linspace(nb, m, t + 1).round().astype(np.int64)
        self.chunks = np.ascontiguousarray(np.stack([bcut[:-1], bcut[1:], ccut[:-1], ccut[1:]], axis=1))
        if getattr(self, "fbuf", None) is None or self.fbuf.shape != (t, self.n, 6):
            self.fbuf = np.zeros((t, self.n, 6))

    def _kernels(self):
        # threads pay only above a few thousand particles (a prange launch costs microseconds)
        if self._use_threads():
            return interaction_forces_parallel, integrate_parallel
        return interaction_forces_serial, integrate_serial

    def run(self, nsteps):
        """Advance nsteps (rebuilding contacts when needed). Returns the mean pick force and mean
        plane forces (forces ON the particles) over these steps."""
        self.pick_force_sum[:] = 0.0
        self.plane_force_sum[:] = 0.0
        left = nsteps
        if self.joint_cohesion is not None:
            from .mechanisms.joints import share_cohesion
            share_cohesion(self)
        while left > 0:
            if len(self.chunks) != (self.threads if self._use_threads() else 1):
                self._set_chunks()
            particles, inter, planes, pick = self.packed()
            done = advance(*self._kernels(), left, self.step, self.dt, self.par, self.skin, particles, inter,
                           self.fbuf, self.chunks, planes, self.pick_on, pick, self.acc)
            self.step += done
            self.time += done * self.dt
            left -= done
            if left > 0:
                self.rebuild()
        return self.pick_force_sum / nsteps, self.plane_force_sum / nsteps

    # ---- diagnostics --------------------------------------------------------------------------
    def strain_energy(self):
        e = interaction_energy(self.pos, self.rad, self.packed()[1], self.par)
        e += wall_energy(self.pos, self.rad, self.plane_pt, self.plane_n, self.pick_on, self.pick_c,
                         self.pick_a, self.pick_geom, self.pick_fs, self.par[laws.EC], self.par[laws.KRATIO])
        return e

    def energy_balance(self):
        a = dict(zip(ACC_NAMES, self.acc.tolist()))
        strain = self.strain_energy()
        work = a["work_walls"] + a["work_prescribed"]
        stored = strain + a["kinetic"] + a["damping"] + a["friction"] + a["bond_break"]
        return {"work": work, "strain": strain, "kinetic": a["kinetic"], "damping": a["damping"],
                "friction": a["friction"], "bond_break": a["bond_break"],
                "relative_error": (work - stored) / max(abs(work), 1e-300)}

    def cracks(self):
        nb = self.nb
        # crack_type 0: a flat joint slit whole at installation, broken without a crack
        b = np.nonzero((self.kind[:nb] == BROKEN) & (self.crack_type[:nb] != 0))[0]
        return b, self.crack_type[b], self.crack_pos[b], self.broken_step[b]

    def intact_bonds(self):
        """The bonds that hold their grains together, for the fragment search (a softened bond stops
        holding before it breaks: mechanisms/softening.py, holding)."""
        nb = self.nb
        ok = softening.holding(self)
        return self.ii[:nb][ok], self.jj[:nb][ok]

    # ---- checkpoint ---------------------------------------------------------------------------
    STATE = ["pos", "vel", "angvel", "rad", "mass", "inertia", "fixmode", "vpresc", "par", "acc",
             "ii", "jj", "kind", "d0", "nprev", "fs", "mb", "mt", "sig_t", "coh", "broken_step",
             "crack_type", "crack_pos", "plane_pt", "plane_n", "plane_v", "pick_c", "pick_a", "pick_v",
             "pick_geom", "pick_fs", "bptr", "bpartner", "joint_slab", "joint_h0", "damage", "flat_frame",
             "flat_bonded"]

    def state(self):
        d = {k: getattr(self, k) for k in self.STATE}
        d.update(step=self.step, time=self.time, dt=self.dt, nb=self.nb, skin=self.skin,
                 pick_on=self.pick_on)
        return d

    def load_state(self, d):
        for k in self.STATE:
            if k in ("joint_slab", "joint_h0") and k not in d:
                setattr(self, k, np.zeros(0, np.int64 if k == "joint_slab" else float))
                continue
            if k in ("flat_frame", "flat_bonded") and k not in d:
                # a checkpoint from before flat-joint bonds: parallel bonds
                self.flat_frame = np.zeros((0, 5)); self.flat_bonded = np.zeros((0, flat_joint.ELEMENTS), np.int8)
                continue
            if k == "damage" and k not in d:
                # a checkpoint from before softening bonds: every bond was brittle
                self.damage = np.zeros(len(d["ii"]))
                continue
            setattr(self, k, np.ascontiguousarray(d[k]).copy())
        if len(self.par) < NPAR:
            # a checkpoint from before the joint parameters (MU_J, NJX..NJZ): they were off
            self.par = np.concatenate([self.par, np.zeros(NPAR - len(self.par))])
        if len(self.pick_geom) < 6:
            self.pick_geom = np.concatenate([self.pick_geom, np.zeros(6 - len(self.pick_geom))])
        self.step = int(d["step"]); self.time = float(d["time"]); self.dt = float(d["dt"])
        self.nb = int(d["nb"]); self.skin = float(d["skin"]); self.pick_on = bool(d["pick_on"])
        self.n = len(self.rad)
        self.force_out = np.zeros((self.n, 3))
        self.plane_force = np.zeros_like(self.plane_pt); self.plane_force_sum = np.zeros_like(self.plane_pt)
        self.pick_force = np.zeros(3); self.pick_force_sum = np.zeros(3)
        self.fbuf = None
        self._set_chunks()
        self.pos_build = self.pos.copy()


def material_par(mat, *, damping, elastic=False, contact_damping=0.0):
    """Law-parameter vector of the bonded-particle model (parallel or flat-joint bonds) from a Material, with the run's local damping and the
    grains' normal dashpot (mechanisms/contact_damping.py)."""
    flat_joint.check(mat.bond_law, mat.slit_fraction, mat.moment_contribution, mat.fracture_energy)
    p = np.zeros(NPAR)
    p[laws.LAW] = laws.LAW_FLAT_JOINT if mat.bond_law == "flat_joint" else laws.LAW_PARALLEL_BOND
    p[laws.EC] = mat.contact_modulus
    p[laws.KRATIO] = mat.stiffness_ratio
    p[laws.MU] = mat.friction
    p[laws.EB] = mat.bond_modulus
    p[laws.LAMBDA] = mat.bond_radius_multiplier
    p[laws.BETA] = mat.moment_contribution
    p[laws.TANPHI_B] = math.tan(math.radians(mat.bond_friction_angle_deg))
    p[laws.DAMP] = damping
    p[laws.ELASTIC] = 1.0 if elastic else 0.0
    p[laws.MU_J] = 0.0          # joint friction: set by mechanisms/joints.py when joints are on
    rolling.check(mat.rolling_resistance)
    p[laws.MU_R] = mat.rolling_resistance
    p[laws.ZETA] = contact_damping
    return p
