"""Rolling resistance at grain contacts (Material.rolling_resistance > 0): a moment that resists two touching
grains rolling over each other, so that a crushed, unbonded zone of spheres interlocks as angular rock debris does.

Why: a sphere rolls over its neighbour for no moment at all, so a packing of unbonded spheres carries shear by
sliding friction alone, and its friction angle stays far below a crushed rock's however large the grain
friction is (spheres roll instead of sliding). Under the pick the rock is crushed first; what that crushed core
carries sets how the load reaches the rock around it.

The law is the elastic-plastic rolling spring of Iwashita & Oda (1998) as Ai et al. (2011) write it (their
type C, without its dashpot: the runs' local damping damps rotations):
- the relative rotation of the pair about axes in the contact plane, (w_j - w_i) dt less its part along the
  normal, loads a moment M on grain i (and -M on j) through a rotational spring of stiffness
  k_r = 2.25 k_n mu_r^2 R_r^2, with k_n the contact's normal stiffness and R_r = r_i r_j / (r_i + r_j);
- |M| is capped at mu_r R_r F_n (F_n the contact's normal force): past it the pair rolls, and the moment
  stays at the cap; the spring's energy above the cap's, (|M_trial|^2 - cap^2) / 2 k_r, is dissipated and
  counted with the friction work;
- M turns with the contact plane as the shear force does, and is forgotten when the pair separates.
mu_r (dimensionless) is the lever arm of the normal force, as a fraction of R_r, at which rolling starts.
Twisting about the normal is left free (it barely changes a packing's strength).

Bonds are untouched: an intact parallel bond carries its own bending moment. A broken bond turns into a contact
with this law; smooth-joint contacts (mechanisms/joints.py) and the walls and the pick have none.
"""
from __future__ import annotations

import math

from numba import njit

RANGE = (0.0, 1.0)


def check(rolling_resistance):
    """ValueError naming the field unless 0 <= mu_r <= 1."""
    lo, hi = RANGE
    if not (isinstance(rolling_resistance, (int, float)) and math.isfinite(rolling_resistance)
            and lo <= rolling_resistance <= hi):
        raise ValueError(f"Material.rolling_resistance = {rolling_resistance!r}: expected a number in [{lo}, {hi}] "
                         "(the rolling lever arm as a fraction of R_r; 0 switches rolling resistance off)")


@njit(cache=True, inline="always", error_model="numpy")
def rolling_stiffness(kn, ri, rj, mu_r):
    """(k_r, R_r) of a contact of normal stiffness kn between grains of radii ri, rj."""
    rr = ri * rj / (ri + rj)
    return 2.25 * kn * mu_r * mu_r * rr * rr, rr


@njit(cache=True, inline="always", error_model="numpy")
def rolling_moment(m0, m1, m2, ax, ay, az, nx, ny, nz, wrx, wry, wrz, kr, cap):
    """(new moment on i (three components), energy dissipated by rolling) from the stored moment m, the contact
    plane's rotation increment a (the shear history's rule), the unit normal n, the relative rotation increment
    wr = (w_j - w_i) dt, the stiffness kr and the cap mu_r R_r F_n."""
    # the stored moment turns with the contact plane, and stays in it
    bx = m0 - (m1 * az - m2 * ay)
    by = m1 - (m2 * ax - m0 * az)
    bz = m2 - (m0 * ay - m1 * ax)
    bp = bx * nx + by * ny + bz * nz
    wn = wrx * nx + wry * ny + wrz * nz
    bx += kr * (wrx - wn * nx) - bp * nx
    by += kr * (wry - wn * ny) - bp * ny
    bz += kr * (wrz - wn * nz) - bp * nz
    mag = math.sqrt(bx * bx + by * by + bz * bz)
    if mag > cap:
        # the energy the spring gives up to the cap: exact also when the cap itself falls with the normal force
        # (cap x the rolled angle would leave (mag - cap)^2 / 2 k_r unaccounted for each such step)
        lost = 0.5 * (mag * mag - cap * cap) / kr
        sc = cap / mag
        return bx * sc, by * sc, bz * sc, lost
    return bx, by, bz, 0.0


@njit(cache=True, inline="always", error_model="numpy")
def rolling_energy(m0, m1, m2, kr):
    """Elastic energy of the rolling spring."""
    return 0.5 * (m0 * m0 + m1 * m1 + m2 * m2) / kr
