"""Joints: persistent planar joints with no tensile strength and Coulomb slip (docs/mechanisms.md).

Geometry. The unit normal of a plane of dip d (from the horizontal) and strike s (its horizontal line
from +y, turning towards +x) is n = (sin d cos s, -sin d sin s, cos d). The planes sit at
n . x = offset + k spacing (k integer), offset drawn as numpy `default_rng(seed).uniform(0, spacing)`
unless the field `offset` fixes it. x is femcut's specimen frame, i.e. the coordinates of the meshes:
  - indentation cube and linear-cut block: x from the near free face x = 0 into the rock, y across
    (the pick's axis or path at y = 0), z up with the top face at z = 0 (the rock at z < 0);
  - virtual UCS / triaxial cylinder: axis z (the load axis), base centre at the origin, top at z = height;
  - virtual Brazilian disc: the disc's axis is z (thickness from z = 0), the load along y, centre at the
    origin (the loaded diameter is the line x = 0).

Elements. An element is a joint element when a plane passes through it: with xi = n . x - offset at its
four vertices, some k spacing lies in (min xi, max xi]. Each joint element carries its joint's unit normal
in a per-element array `jn` (Ne, 4): n and a flag 1 in the last column; the array has no rows without
joints, so the kernel then reads nothing. Only joint elements do the extra work.

Law, applied to the element's nominal stress s after the rock's own damage update (`joint_cap`), with the
traction on the plane t = s n, its normal part s_n = n . t (tension positive), v = t - s_n n, tau = |v|:
  - intact joint: the rock's stress s, until
      - s_n > 0 (no tension across the plane): the joint opens; or
      - tau > c_j - s_n tan(phi_j) (Coulomb): the joint slips;
    either way it has failed for good (its cohesion c_j is gone);
  - failed joint, open (s_n > 0): no traction on the plane;
  - failed joint, closed: compression across the plane, s_n n(x)n, and friction along it,
    tau' (n(x)m + m(x)n), m = v / tau, tau' = min(tau, -s_n tan(phi_j));
  and, failed, only `IN_PLANE_RETENTION` (0.05) of the rock's stress in the plane (s minus its traction
  part). That is a choice: the elements a plane cuts form a zig-zag band that is not aligned with it, and a
  slip across such a band strains its elements in the plane too. Keeping all of the rock's in-plane stress
  there (ubiquitous-joint plasticity) locks the slip: smoke UCS cylinder, joint at 30 deg to the axis,
  8.1 MPa against Jaeger's 3.5 (45 deg: 10.8 against 4.7). Keeping none leaves the failed band without
  stiffness in three strain modes: in a smoke linear cut with vertical joints 20 mm apart the bands distorted
  and eroded (cut volume 2.8 cm3 against 0.02). With 0.05: 3.5 and 5.3 MPa, 0.05 cm3. It is a numerical
  residual, like the shear retention factor of smeared-crack models, not a measured property.
  The stress is recomputed from the total strain each step, so a slipping joint is perfectly plastic in
  shear on its plane with no dilatancy.
  `cohesion` (c_j, default 0) is femcut's own field, for verification; with it 0 the joint has only
  friction from the start (it still counts as intact until it first slips or opens).
Crack bits (the element's `crack` byte): 4 the joint has failed (cohesion lost), 8 the joint is open now.
An opening counts as a tensile crack (bit 1), a slip as a shear crack (bit 2). An open joint element holds
nothing together: the fragment search leaves it out, as it does tensile cracks.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from numba import njit

from ._validate import check_range

JOINT_FAILED = 4
JOINT_OPEN = 8
# Share of the rock's in-plane stress a failed joint element keeps (see the module docstring): like the shear
# retention factor of smeared-crack models, a small residual stiffness for the modes the joint releases
# nothing into. 0 leaves those modes without stiffness (failed bands distorted and eroded in a smoke cut: cut
# volume x100), 1 locks the slip of a non-aligned band (smoke UCS, joint at 30 deg: 8.1 MPa, Jaeger 3.5).
IN_PLANE_RETENTION = 0.05


@dataclasses.dataclass(frozen=True)
class Joints:
    spacing: float                      # m, > 0
    dip_deg: float = 90.0               # deg, in [0, 90]
    strike_deg: float = 0.0             # deg, in [-360, 360]
    friction_angle_deg: float = 30.0    # theta, deg, in [0, 60]
    seed: int = 0
    cohesion: float = 0.0               # Pa, >= 0 (femcut's own: joint cohesion, for verification)
    offset: float | None = None         # m (femcut's own: fixes the planes' offset instead of the seed's draw)

    def __post_init__(self):
        check_range("Joints", "spacing", self.spacing, 0.0, math.inf, lo_open=True, hi_open=True)
        check_range("Joints", "dip_deg", self.dip_deg, 0.0, 90.0)
        check_range("Joints", "strike_deg", self.strike_deg, -360.0, 360.0)
        check_range("Joints", "friction_angle_deg", self.friction_angle_deg, 0.0, 60.0)
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"Joints.seed = {self.seed!r} must be an integer >= 0")
        check_range("Joints", "cohesion", self.cohesion, 0.0, 1e9)
        if self.offset is not None:
            check_range("Joints", "offset", self.offset, -math.inf, math.inf, lo_open=True, hi_open=True)

    @property
    def normal(self) -> np.ndarray:
        d, s = math.radians(self.dip_deg), math.radians(self.strike_deg)
        return np.array([math.sin(d) * math.cos(s), -math.sin(d) * math.sin(s), math.cos(d)])

    def plane_offset(self) -> float:
        if self.offset is not None:
            return float(self.offset)
        return float(np.random.default_rng(self.seed).uniform(0.0, self.spacing))

    def element_normals(self, points: np.ndarray, conn: np.ndarray) -> np.ndarray:
        """(Ne, 4): the unit normal and a flag 1 for the elements a plane passes through, zeros elsewhere."""
        n = self.normal
        xi = points[conn] @ n - self.plane_offset()          # (Ne, 4)
        lo, hi = xi.min(axis=1), xi.max(axis=1)
        k = np.floor(hi / self.spacing)
        cut = k * self.spacing > lo
        out = np.zeros((conn.shape[0], 4))
        out[cut, :3] = n
        out[cut, 3] = 1.0
        return out

    def kernel_params(self) -> tuple[float, float]:
        """(tan phi_j, c_j) for the material's packed parameter vector."""
        return math.tan(math.radians(self.friction_angle_deg)), float(self.cohesion)




@njit(inline="always", cache=True)
def joint_cap(e, s00, s11, s22, s01, s02, s12, jn, tan_phi, coh, crack):
    """The element's stress with its joint's law applied (see the module docstring)."""
    n0, n1, n2 = jn[e, 0], jn[e, 1], jn[e, 2]
    t0 = s00 * n0 + s01 * n1 + s02 * n2
    t1 = s01 * n0 + s11 * n1 + s12 * n2
    t2 = s02 * n0 + s12 * n1 + s22 * n2
    sn = t0 * n0 + t1 * n1 + t2 * n2
    v0, v1, v2 = t0 - sn * n0, t1 - sn * n1, t2 - sn * n2
    tau = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    cr = crack[e]
    if sn > 0.0:                                   # tension across the plane: the joint opens
        cr = cr | JOINT_FAILED | JOINT_OPEN | 1
        crack[e] = cr
        a = 0.0                                    # the traction on the plane: none
        f = 0.0
    else:
        cr = cr & ~JOINT_OPEN
        if (cr & JOINT_FAILED) == 0:
            if tau <= coh - sn * tan_phi:          # intact joint below its Coulomb line: the rock's stress
                crack[e] = cr
                return s00, s11, s22, s01, s02, s12
            cr = cr | JOINT_FAILED | 2             # slips: the cohesion is gone for good
        crack[e] = cr
        lim = -sn * tan_phi
        a = 1.0                                    # compression across the plane ...
        f = 1.0 if tau <= lim else lim / tau       # ... and friction along it
    # traction part T = sn n(x)n + (n(x)v + v(x)n); the rest s - T is the rock's stress in the plane
    r = IN_PLANE_RETENTION
    tn00, tn11, tn22 = sn * n0 * n0 + 2.0 * n0 * v0, sn * n1 * n1 + 2.0 * n1 * v1, sn * n2 * n2 + 2.0 * n2 * v2
    tn01, tn02, tn12 = sn * n0 * n1 + n0 * v1 + v0 * n1, sn * n0 * n2 + n0 * v2 + v0 * n2, sn * n1 * n2 + n1 * v2 + v1 * n2
    sa, fa = a * sn, f
    return (sa * n0 * n0 + 2.0 * fa * n0 * v0 + r * (s00 - tn00), sa * n1 * n1 + 2.0 * fa * n1 * v1 + r * (s11 - tn11),
            sa * n2 * n2 + 2.0 * fa * n2 * v2 + r * (s22 - tn22),
            sa * n0 * n1 + fa * (n0 * v1 + v0 * n1) + r * (s01 - tn01),
            sa * n0 * n2 + fa * (n0 * v2 + v0 * n2) + r * (s02 - tn02),
            sa * n1 * n2 + fa * (n1 * v2 + v1 * n2) + r * (s12 - tn12))
