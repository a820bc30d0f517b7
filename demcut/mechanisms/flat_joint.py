"""Flat-joint bonds (Material.bond_law = "flat_joint"): each bond is a flat interface of four elements that
break one by one, after Potyondy (2012), instead of a parallel bond that breaks whole.

Why: a parallel bond breaks as soon as the stress at its most stretched edge reaches its strength, and the two
grains then roll over each other freely. In compression the grain chains fail by bending, so a parallel-bond
packing is weak in compression for its tensile strength (UCS/BTS 5-12 here, against 17.9 for layer aD); the
moment factor beta of the peak stress is then the only knob that lifts the ratio. A flat interface that has
cracked on its stretched side still presses on its other side, so it still resists the grains' rotation and
carries shear by friction there: compression loads it to failure much later than tension does. The moment
factor plays no part. Measured at coarse (demcut/README.md): UCS/BTS 8.4 at gamma 1.2 (the parallel bond 5.6
with beta 1), near 8 at gamma 1.5 and 1.8; interfaces left unbonded at installation (slits), which lift the
ratio in Potyondy's model, lower it here, so the calibration's ratio knob is c_b / sigma_b.

The interface (disc of radius R_b = lambda min(r_i, r_j), area A, on the plane through the bond's middle):
- four elements of area A/4 at +-rho e1 and +-rho e2 in the plane, rho = R_b / sqrt(2), with (e1, e2) a frame
  that turns with the bond. This spacing gives the interface the parallel bond's bending stiffness
  k_n I (I = pi R_b^4 / 4): intact and elastic, the two laws give the same forces and moments.
- an element's normal opening is the bond's, d - d0, plus the bending rotation's part at its position, stored
  as the two openings b1, b2 along e1 and e2 (the elements opposite have -b1, -b2); its force is k_n A/4 times
  that opening (k_n = E_b / L per unit area, as the parallel bond).
- a bonded element carries tension and compression and breaks when its tensile stress reaches sigma_b
  (its stored energy is released); a broken or slit element carries compression only. The moment of the
  elements' forces about the interface's centre is the bond's bending moment.
- shear: one shear force (stiffness k_s A) for the interface. Its capacity is the bonded elements' cohesion,
  sum A/4 (c_b - sigma_e tan phi_b), plus friction mu on the unbonded elements' compression. Past it every
  bonded element fails in shear at once. The twist moment is carried while an element is bonded.
- once no element is bonded the bond is broken (a crack, of the mode of its last failure), but the interface
  stays: its elements carry compression, its shear force slips at mu times their compression, and so it still
  resists the grains' rolling, up to the moment of its compression at the lever arm rho. Its twist is free.
  An open element carries nothing and closes again where it opened. When all four are open by more than the
  interface's radius R_b (PARTING), the grains have parted and no longer mate: the interface is forgotten
  (flat_bonded[k, 0] = -1), and the pair is an ordinary grain contact from then on (with rolling resistance
  if that is on). Scope cut against Potyondy's law: his elements each carry their own shear force.
- slit_fraction: the share of the interfaces left unbonded at installation (Potyondy's slit joints), drawn per
  interface from the run's seed. A slit interface starts as a broken bond with no crack recorded: it carries
  compression and friction and resists rolling from its installation distance on, but no tension.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._check import in_range

LAWS = ("parallel_bond", "flat_joint")
SLIT_RANGE = (0.0, 0.9)
ELEMENTS = 4
# a broken interface is forgotten once all its elements are open by more than this share of its radius R_b:
# its grains have parted and no longer mate (while less apart, it closes again where it opened)
PARTING = 1.0
SQRT_HALF = math.sqrt(0.5)


def check(bond_law, slit_fraction, moment_contribution, fracture_energy):
    """ValueError naming the field unless the bond law is known and its slit fraction in range; a flat joint
    refuses the fields it has no use for (the moment factor, softening)."""
    if bond_law not in LAWS:
        raise ValueError(f"Material.bond_law = {bond_law!r}: expected one of {', '.join(LAWS)}")
    in_range("Material", "slit_fraction", slit_fraction, *SLIT_RANGE)
    if bond_law == "parallel_bond" and slit_fraction != 0.0:
        raise ValueError(f"Material.slit_fraction = {slit_fraction!r}: only a flat_joint bond law has slits "
                         "(bond_law is parallel_bond); expected 0")
    if bond_law == "flat_joint" and moment_contribution != 1.0:
        raise ValueError(f"Material.moment_contribution = {moment_contribution!r}: a flat joint's elements carry "
                         "its moment themselves; expected 1 with bond_law flat_joint")
    if bond_law == "flat_joint" and fracture_energy != 0.0:
        raise ValueError(f"Material.fracture_energy = {fracture_energy!r}: flat-joint elements are brittle "
                         "(softening is a parallel-bond law); expected 0 with bond_law flat_joint")


def install(normals, slit_fraction, rng):
    """(frame, bonded) for new bonds along the unit `normals` (n, 3): each bond's frame vector e1 and zero
    openings (n, 5), and its elements' bonded flags (n, 4). Draws from rng only when slit_fraction > 0."""
    n = len(normals)
    bonded = np.ones((n, ELEMENTS), np.int8)
    if slit_fraction > 0.0:
        bonded[rng.random(n) < slit_fraction] = 0
    # e1: the normal crossed with the coordinate axis it is least aligned with
    axis = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    e1 = np.cross(normals, axis)
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    frame = np.zeros((n, 5))
    frame[:, :3] = e1
    return np.ascontiguousarray(frame), np.ascontiguousarray(bonded)


def unbond_fully_slit(sim):
    """A slit interface (no element bonded) starts as a broken bond with no crack recorded; its elements are
    force-free at the installation distance, so the packing's locked-in overlaps are not released as energy
    from nowhere."""
    from .. import laws
    if len(sim.flat_bonded) == 0:
        return
    slit = ~sim.flat_bonded.any(axis=1)
    sim.kind[:sim.nb][slit] = laws.BROKEN


@njit(cache=True, error_model="numpy")
def element_force(opening, bonded, k_element):
    """Normal force of one element (tension positive): linear while bonded, compression only once not."""
    f = k_element * opening
    if bonded <= 0 and f > 0.0:
        return 0.0
    return f


@njit(cache=True, error_model="numpy")
def element_energy(opening, bonded, k_element):
    if bonded <= 0 and opening > 0.0:
        return 0.0
    return 0.5 * k_element * opening * opening


@njit(cache=True, error_model="numpy")
def turn(k, frame, nx, ny, nz, ax, ay, az, wrx, wry, wrz, Rb):
    """Turn interface k's frame with its plane (rotation vector a, the rule the stored shear force follows)
    and add the bending part of the relative rotation increment wr to its openings b1, b2."""
    ex = frame[k, 0]; ey = frame[k, 1]; ez = frame[k, 2]
    c0 = ey * az - ez * ay
    c1 = ez * ax - ex * az
    c2 = ex * ay - ey * ax
    ex -= c0; ey -= c1; ez -= c2
    p = ex * nx + ey * ny + ez * nz
    ex -= p * nx; ey -= p * ny; ez -= p * nz
    s = 1.0 / np.sqrt(ex * ex + ey * ey + ez * ez)
    frame[k, 0] = ex * s; frame[k, 1] = ey * s; frame[k, 2] = ez * s
    px, py, pz = _second(frame, k, nx, ny, nz)
    # opening at +rho e: e . (n x theta) rho; theta's twist part drops out of n x theta
    w0 = ny * wrz - nz * wry
    w1 = nz * wrx - nx * wrz
    w2 = nx * wry - ny * wrx
    rho = SQRT_HALF * Rb
    frame[k, 3] += rho * (w0 * frame[k, 0] + w1 * frame[k, 1] + w2 * frame[k, 2])
    frame[k, 4] += rho * (w0 * px + w1 * py + w2 * pz)


@njit(cache=True, error_model="numpy")
def _second(frame, k, nx, ny, nz):
    """The frame's second vector p = n x e1."""
    ex = frame[k, 0]; ey = frame[k, 1]; ez = frame[k, 2]
    return ny * ez - nz * ey, nz * ex - nx * ez, nx * ey - ny * ex


@njit(cache=True, error_model="numpy")
def forces(k, frame, bonded, nx, ny, nz, opening, Rb, knb, tensile, cohesion, tan_phi, friction, elastic,
           unbond_all):
    """The elements' forces at the bond's normal opening: bonded elements that reach the tensile strength
    break first (all bonded ones with unbond_all: a shear failure). Returns (normal force (tension positive, on i
    along +n), bending moment on i (3), energy released by the elements that broke, elements still bonded,
    the shear capacity: the bonded elements' c_b - sigma_e tan phi_b (never below 0) on A/4 each plus friction
    on the unbonded elements' compression, the elements' total compression, elements open past
    PARTING x R_b)."""
    ke = 0.25 * knb * np.pi * Rb * Rb
    area_e = 0.25 * np.pi * Rb * Rb
    released = 0.0
    fn = 0.0
    m1 = 0.0      # moment arm sums: (F(+e1) - F(-e1)) and (F(+p) - F(-p))
    m2 = 0.0
    n_bonded = 0
    capacity = 0.0
    squeeze = 0.0
    n_open = 0
    for el in range(4):
        sign = 1.0 if el < 2 else -1.0
        u = opening + sign * (frame[k, 3] if el % 2 == 0 else frame[k, 4])
        bd = bonded[k, el]
        if bd > 0 and not elastic and (unbond_all or ke * u >= tensile * area_e):
            if u > 0.0:
                released += 0.5 * ke * u * u
            bonded[k, el] = 0
            bd = 0
        f = element_force(u, bd, ke)
        fn += f
        if el % 2 == 0:
            m1 += sign * f
        else:
            m2 += sign * f
        if bd > 0:
            n_bonded += 1
            c = cohesion * area_e - f * tan_phi
            if c > 0.0:
                capacity += c
        elif f < 0.0:
            capacity -= friction * f
        if f < 0.0:
            squeeze -= f
        if u > PARTING * Rb:
            n_open += 1
    # moment on i of the elements' forces (+f n at rho e): rho (m1 e1 x n + m2 p x n)
    ex = frame[k, 0]; ey = frame[k, 1]; ez = frame[k, 2]
    px, py, pz = _second(frame, k, nx, ny, nz)
    rho = SQRT_HALF * Rb
    mx = rho * (m1 * (ey * nz - ez * ny) + m2 * (py * nz - pz * ny))
    my = rho * (m1 * (ez * nx - ex * nz) + m2 * (pz * nx - px * nz))
    mz = rho * (m1 * (ex * ny - ey * nx) + m2 * (px * ny - py * nx))
    return fn, mx, my, mz, released, n_bonded, capacity, squeeze, n_open


@njit(cache=True, error_model="numpy")
def stored_energy(k, frame, bonded, opening, Rb, knb):
    """Elastic energy of the elements' normal springs."""
    ke = 0.25 * knb * np.pi * Rb * Rb
    e = 0.0
    for el in range(4):
        sign = 1.0 if el < 2 else -1.0
        u = opening + sign * (frame[k, 3] if el % 2 == 0 else frame[k, 4])
        e += element_energy(u, bonded[k, el], ke)
    return e


def bonded_share(sim):
    """Share of the intact bonds' elements still bonded (1 for a parallel-bond packing)."""
    from .. import laws
    if int(sim.par[laws.LAW]) != laws.LAW_FLAT_JOINT or sim.nb == 0:
        return 1.0
    intact = sim.kind[:sim.nb] == laws.INTACT
    return float(sim.flat_bonded[intact].mean()) if intact.any() else 0.0
