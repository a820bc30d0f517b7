"""Rigid conical pick with a spherical tip: signed distance and node-to-surface penalty contact.

Pick state vector (float64, see `pick_vector`): tip-sphere centre c (3), axis a from tip to shank (3),
half-angle alpha, tip radius r_t, friction mu, velocity (3), and s_f, the axial position (from c) of a
worn flat normal to the axis (-inf: no flat; mechanisms/wear.py). Geometry from docs/physics.md ("The pick"): with w = x - c,
s = w.a, rho = |w - s a|, the nearest pick point is on the sphere when s cos(alpha) + rho sin(alpha) < 0.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

N_PICK = 13  # c(0:3) a(3:6) alpha(6) r_t(7) mu(8) v(9:12) s_f(12)


def pick_vector(centre, axis, tip_angle_deg, tip_radius, friction, velocity, flat=-math.inf) -> np.ndarray:
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    return np.concatenate([np.asarray(centre, float), a, [math.radians(tip_angle_deg) / 2, tip_radius,
                                                           friction], np.asarray(velocity, float), [flat]])


@njit(inline="always", cache=True)
def cone_distance(x0, x1, x2, pk):
    """Signed distance of point x to the pick (negative inside) and the pick's outward normal there.

    With a worn flat at s_f = pk[12] the pick is the spherocone cut by the half-space s >= s_f: inside it
    the distance is the larger of the two (both convex), outside that is a lower bound (candidates only)."""
    w0, w1, w2 = x0 - pk[0], x1 - pk[1], x2 - pk[2]
    s = w0 * pk[3] + w1 * pk[4] + w2 * pk[5]
    d_flat = pk[12] - s
    d, n0, n1, n2 = spherocone_distance(w0, w1, w2, s, pk)
    if d_flat > d:
        return d_flat, -pk[3], -pk[4], -pk[5]
    return d, n0, n1, n2


@njit(inline="always", cache=True)
def spherocone_distance(w0, w1, w2, s, pk):
    """Signed distance and outward normal of the cone with its tangent tip sphere (w = x - c, s = w . a)."""
    r0, r1, r2 = w0 - s * pk[3], w1 - s * pk[4], w2 - s * pk[5]
    rho = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    ca, sa, rt = math.cos(pk[6]), math.sin(pk[6]), pk[7]
    if s * ca + rho * sa < 0.0:
        wn = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        if wn < 1e-300:
            return -rt, -pk[3], -pk[4], -pk[5]
        return wn - rt, w0 / wn, w1 / wn, w2 / wn
    if rho < 1e-300:  # on the axis above the tip centre (deep inside): any flank direction is nearest
        return -s * sa - rt, ca * 1.0 - sa * pk[3], -sa * pk[4], -sa * pk[5]
    e0, e1, e2 = r0 / rho, r1 / rho, r2 / rho
    return (rho * ca - s * sa - rt, ca * e0 - sa * pk[3], ca * e1 - sa * pk[4], ca * e2 - sa * pk[5])


@njit(cache=True)
def candidate_nodes(x_ref, u, node_live, pk, margin):
    """Nodes of live elements within `margin` of the pick surface (re-selected every chunk)."""
    n = x_ref.shape[0]
    keep = np.zeros(n, np.bool_)
    for i in range(n):
        if node_live[i] > 0:
            d, _, _, _ = cone_distance(x_ref[i, 0] + u[i, 0], x_ref[i, 1] + u[i, 1], x_ref[i, 2] + u[i, 2], pk)
            keep[i] = d < margin
    return np.nonzero(keep)[0]


@njit(inline="always", cache=True)
def apply_contact(cand, x_ref, u, v, mass, node_live, kpen, pk, dt, force, out):
    """Penalty normal force kpen * penetration, Coulomb friction capped at the sticking force.

    Writes the force on the rock at candidate j to force[j] (a residual: positive pushes the node; zero
    where there is no contact; `integrate` adds it to the node's residual); returns the force on the pick
    in out[0:3] and the friction dissipation of this step in out[3]. The tangential force is
    min(mu Fn, m |v_t| / dt): the smaller of sliding friction and the force that stops the relative
    tangential motion in one step (stable in explicit time stepping, no stick state to carry).
    """
    mu = pk[8]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0
    out[3] = 0.0
    for j in range(cand.shape[0]):
        i = cand[j]
        force[j, 0] = 0.0
        force[j, 1] = 0.0
        force[j, 2] = 0.0
        if node_live[i] == 0:
            continue
        d, n0, n1, n2 = cone_distance(x_ref[i, 0] + u[i, 0], x_ref[i, 1] + u[i, 1], x_ref[i, 2] + u[i, 2], pk)
        if d >= 0.0:
            continue
        fn = -kpen[i] * d
        f0, f1, f2 = fn * n0, fn * n1, fn * n2
        if mu > 0.0:
            r0, r1, r2 = v[i, 0] - pk[9], v[i, 1] - pk[10], v[i, 2] - pk[11]
            rn = r0 * n0 + r1 * n1 + r2 * n2
            t0, t1, t2 = r0 - rn * n0, r1 - rn * n1, r2 - rn * n2
            vt = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            if vt > 1e-12:
                ftm = min(mu * fn, mass[i] * vt / dt)
                f0 -= ftm * t0 / vt
                f1 -= ftm * t1 / vt
                f2 -= ftm * t2 / vt
                out[3] += ftm * vt * dt
        force[j, 0] = f0
        force[j, 1] = f1
        force[j, 2] = f2
        out[0] -= f0
        out[1] -= f1
        out[2] -= f2


@njit(cache=True)
def penalty_energy(cand, x_ref, u, node_live, kpen, pk):
    e = 0.0
    for j in range(cand.shape[0]):
        i = cand[j]
        if node_live[i] == 0:
            continue
        d, _, _, _ = cone_distance(x_ref[i, 0] + u[i, 0], x_ref[i, 1] + u[i, 1], x_ref[i, 2] + u[i, 2], pk)
        if d < 0.0:
            e += 0.5 * kpen[i] * d * d
    return e
