"""Joints: persistent planar joints with no tensile strength.

Geometry (docs/mechanisms.md): unit normal n = (sin dip cos strike, -sin dip sin strike, cos dip);
planes at n . x = offset + k spacing (k integer), offset = numpy default_rng(seed).uniform(0, spacing)
unless `offset` is given. x is the point in the **specimen frame**: origin at the specimen's corner,
x from the near free face (x = 0) into the rock, y across, z up from the specimen's base. The linear
cut's block, the virtual tests' specimens (UCS prism [0, w]^2 x [0, 2w], load along z; Brazilian disc
in the box [0, D] x [0, D/2] x [0, D], axis along y, load along z) are that frame; the indentation's
modelled region is shifted into it (it is the top of the specimen, centred in y, at the free face).

Physics: every particle gets the index of the slab between two planes its centre lies in (at
bonding). A bond whose two particle centres lie in different slabs is no bond: it becomes a joint
contact (engine kind BROKEN, crack_type JOINT), with no tensile strength and a Coulomb friction
coefficient tan(friction_angle) instead of the particles' friction. These former bonds are smooth
joints (the translational part of Mas Ivars et al.'s smooth-joint model): their normal is the joint's
normal, not the line of centres, their closure is measured along it from the separation at bonding
(kept in crack_pos[k, 0]), the force passes through the centres, and they act while the two grains
still face each other (in-plane offset < r_i + r_j). So the pair slides along the plane instead of
riding over the other grain, and the joint is as smooth as its plane (a joint of sphere contacts is
rough at the grain scale: its slip strength at cohesion 0 was ~70 % of the intact UCS at beta_n 60 deg).
Contacts that form later between particles of different slabs (after slip) are smooth joints too,
flagged at every neighbour-list rebuild, their closure measured from the two grains' separation along
the normal at bonding (so two blocks that only slide stay force-free across the joint, whichever
grains face each other); they carry no cohesion. (With sphere contacts there the stress rose again
after a slip of about a grain radius: 12.19 MPa at beta 45 against a 7-7.7 MPa first-slip plateau.) The joint friction and normal travel in the
packed law parameters (laws.MU_J, NJX..NJZ), the flag in the per-interaction crack_type array, so the
kernel signature does not grow.

Joint cohesion (`cohesion`, Pa, this solver's own field, default 0, for verification against Jaeger's
plane of weakness): a shear-only strength. Each smooth joint whose pair touched at bonding carries a
cohesive force c_k (stored in the per-interaction `coh` array, N for joint contacts) added to its
Coulomb limit, mu_j F_n + c_k, perfectly plastic (kept while it slips, as Jaeger's criterion assumes the
whole c + sigma_n tan(phi_j) mobilised at slip; a brittle c_k, lost at the first slip, failed
progressively and gave 0.43-0.48 of Jaeger's strength at smoke size); it never carries tension. A plane's
c_k add up to cohesion x the plane's area inside the specimen, estimated from the particles the plane cuts
(Delesse: the solid fraction of a section equals the solid fraction of the volume):
sum pi (r^2 - d^2) / (1 - porosity). That strength is shared among the plane's pairs in contact, in
proportion to their bond areas, before every run of steps (`share_cohesion`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._check import in_range

JOINT = 3        # crack_type flag of a joint contact (1 tensile, 2 shear crack)


@dataclass(frozen=True)
class Joints:
    spacing: float                       # m, > 0
    dip_deg: float = 90.0                # deg, [0, 90]
    strike_deg: float = 0.0              # deg, [-180, 180]
    friction_angle_deg: float = 30.0     # theta, deg, [0, 60]
    seed: int = 0
    offset: float | None = None          # m: fixed plane position n . x = offset (None: drawn from seed)
    cohesion: float = 0.0                # Pa: joint cohesion (shear only), see the module docstring

    def __post_init__(self):
        in_range("Joints", "spacing", self.spacing, 0.0, 1e3, low_open=True, unit="m")
        in_range("Joints", "dip_deg", self.dip_deg, 0.0, 90.0, unit="deg")
        in_range("Joints", "strike_deg", self.strike_deg, -180.0, 180.0, unit="deg")
        in_range("Joints", "friction_angle_deg", self.friction_angle_deg, 0.0, 60.0, unit="deg")
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool) or self.seed < 0:
            raise ValueError(f"Joints.seed = {self.seed!r}: expected an integer >= 0")
        if self.offset is not None:
            in_range("Joints", "offset", self.offset, -1e3, 1e3, unit="m")
        in_range("Joints", "cohesion", self.cohesion, 0.0, 1e9, unit="Pa")

    # ---- geometry ------------------------------------------------------------------------------
    @property
    def normal(self):
        d, s = math.radians(self.dip_deg), math.radians(self.strike_deg)
        return np.array([math.sin(d) * math.cos(s), -math.sin(d) * math.sin(s), math.cos(d)])

    @property
    def plane_offset(self):
        if self.offset is not None:
            return float(self.offset)
        return float(np.random.default_rng(self.seed).uniform(0.0, self.spacing))

    def slab(self, pos_specimen):
        """Index of the slab (between consecutive planes) each point lies in."""
        return np.floor((pos_specimen @ self.normal - self.plane_offset) / self.spacing).astype(np.int64)

    # ---- physics -------------------------------------------------------------------------------
    def apply(self, sim, *, frame_shift=(0.0, 0.0, 0.0), porosity=0.4):
        """Turn the bonds across the planes into joint contacts (call after sim.bond, before running)."""
        from ..laws import BROKEN, MU_J, NJX, NJY, NJZ
        xs = sim.pos + np.asarray(frame_shift, float)
        slab = self.slab(xs)
        sim.joint_slab = slab
        sim.joint_h0 = sim.pos @ self.normal       # each grain's position along the normal at bonding
        sim.par[MU_J] = math.tan(math.radians(self.friction_angle_deg))
        sim.par[NJX], sim.par[NJY], sim.par[NJZ] = self.normal
        nb = sim.nb
        i, j = sim.ii[:nb], sim.jj[:nb]
        cross = slab[i] != slab[j]
        k = np.nonzero(cross)[0]
        sim.kind[k] = BROKEN
        sim.crack_type[k] = JOINT
        sim.sig_t[k] = 0.0
        sim.mb[k] = 0.0
        sim.mt[k] = 0.0
        sim.coh[k] = 0.0
        # smooth joint: the pair's closure is measured along the joint normal from its separation now
        d = sim.pos[j[k]] - sim.pos[i[k]]
        sim.crack_pos[k, 0] = np.abs(d @ self.normal)
        sim.crack_pos[k, 1:] = 0.0
        if self.cohesion > 0.0 and len(k):
            r = sim.rad
            touching = sim.d0[k] <= r[i[k]] + r[j[k]]
            lam = sim.par[5]                           # laws.LAMBDA
            area_b = np.pi * (lam * np.minimum(r[i[k]], r[j[k]])) ** 2
            plane = np.minimum(slab[i[k]], slab[j[k]])  # the plane between slab m and m + 1
            h = xs @ self.normal - self.plane_offset
            planes, plane_index = np.unique(plane[touching], return_inverse=True)
            strength = np.zeros(len(planes))
            for q, m in enumerate(planes):
                d = h - (m + 1) * self.spacing
                cut = np.abs(d) < r
                strength[q] = self.cohesion * float((np.pi * (r[cut] ** 2 - d[cut] ** 2)).sum() / (1.0 - porosity))
            # the run shares each plane's strength among its pairs in contact (share_cohesion, before every
            # run of steps); until the first share, among all the pairs that touched at bonding
            sim.joint_cohesion = {"pairs": k[touching], "plane": plane_index, "area": area_b[touching],
                                  "strength": strength}
            sim.coh[k[touching]] = (strength / np.bincount(plane_index, weights=area_b[touching]))[plane_index] \
                * area_b[touching]
        sim.n_joint_bonds = int(len(k))
        return int(len(k))


def share_cohesion(sim):
    """Share each joint plane's cohesive strength (cohesion x its area) among the plane's pairs that are in
    contact now, in proportion to their bond areas. Called by the engine before every run of steps when a
    joint has cohesion.

    Why not a fixed share per pair: under load, a third of the pairs that touched at bonding open (the stress
    across a granular plane goes through force chains), and with fixed shares their cohesion was lost. The
    plane then held 68 % of c at sigma_n 1.2 MPa and 81 % at 3.8 MPa in the coarse Jaeger test (0.68 and
    0.81 of Jaeger's strength at beta 30 and 45 deg). A joint's cohesion is a property of its nominal area, as
    a shear test measures it, over the same uneven contact. An open pair keeps the share it would have if it
    closed; it carries nothing while open."""
    from ..laws import NJX, NJZ            # laws imports this package
    jc = sim.joint_cohesion
    k = jc["pairs"]
    i, j = sim.ii[k], sim.jj[k]
    d = sim.pos[j] - sim.pos[i]
    n = sim.par[NJX:NJZ + 1]
    gn = np.abs(d @ n)
    reach = sim.rad[i] + sim.rad[j]
    # the smooth-joint pair's contact test of the kernel (laws.py): closed along the normal, still facing
    touching = (sim.crack_pos[k, 0] - gn > 0.0) & ((d * d).sum(axis=1) - gn * gn < reach * reach)
    in_contact = np.bincount(jc["plane"], weights=np.where(touching, jc["area"], 0.0),
                             minlength=len(jc["strength"]))
    every = np.bincount(jc["plane"], weights=jc["area"], minlength=len(jc["strength"]))
    per_area = jc["strength"] / np.where(in_contact > 0.0, in_contact, every)
    sim.coh[k] = per_area[jc["plane"]] * jc["area"]


def flag_contacts(sim, first):
    """Flag the neighbour-list contacts (from index `first`) between particles of different slabs as
    smooth joints (no cohesion), their closure measured from the two grains' separation along the
    normal at bonding. Called by the engine at every rebuild when joints are on."""
    slab = sim.joint_slab
    ci, cj = sim.ii[first:], sim.jj[first:]
    cross = np.nonzero(slab[ci] != slab[cj])[0]
    sim.crack_type[first + cross] = JOINT
    sim.crack_pos[first + cross, 0] = np.abs(sim.joint_h0[cj[cross]] - sim.joint_h0[ci[cross]])
