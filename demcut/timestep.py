"""The time step: a bound on the highest natural frequency of the packing, from its stiffness matrix.

Central differences are stable while dt < 2 / omega_max, omega_max^2 the largest eigenvalue of
M^-1/2 K M^-1/2 over the free degrees of freedom (three translations and three rotations a particle).
Gershgorin's theorem bounds that eigenvalue by the largest absolute row sum of the scaled matrix, which
one pass over the interactions gives without forming K. Every pair in the interaction list counts as
if it were touching (a bond with the stiffer of its bond and contact springs, a neighbour-list pair
with the contact springs), and every particle gets the spring of a wall or the pick on top, so the
bound covers any state in which only those pairs touch. `safety` < 1 leaves room for the contacts a
crushed zone makes later.

On the coarse linear cut of layer b (5,561 particles) the bound is 1.8e-7 s, the step from the bonded
matrix's largest eigenvalue (scipy's eigsh) 2.9e-7 s, and the older per-pair estimate, 0.25 min
sqrt(m_eff / k), gave 7.4e-8 s.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import laws

# 0.7 x the bound: 0.43 x the exact bonded step of the coarse cut of b, 1.70x the older step there.
# benchmarks/dem_timestep.py, halving it (0.35): an elastic indentation's force within 1 %, a 5 mm cut's mean
# force within 2 % over three seeds (1.023, Welch p 0.94); the cut's crack count is 21 % higher at 0.7 on
# every seed (1,353 against 1,120), and on seed 0 it is not converged at the older step either (1,089 there, 953 at 0.35).
DT_SAFETY = 0.7


@njit(cache=True)
def _row_sums(pos, rad, mass, inertia, free, ii, jj, nb, law, Ec, kratio, Eb, lam, mu_r):
    """Absolute row sums of M^-1/2 K M^-1/2 (6 dofs a particle: ux uy uz, rx ry rz)."""
    n = len(rad)
    rows = np.zeros(6 * n)
    ke = np.zeros((12, 12))
    bd = np.zeros((3, 12))
    scale = np.zeros(12)
    dofs = np.zeros(12, np.int64)
    for k in range(len(ii)):
        i = ii[k]; j = jj[k]
        if not (free[i] or free[j]):
            continue
        ri = rad[i]; rj = rad[j]
        L = ri + rj
        rmin = min(ri, rj)
        dx = pos[j, 0] - pos[i, 0]; dy = pos[j, 1] - pos[i, 1]; dz = pos[j, 2] - pos[i, 2]
        d = np.sqrt(dx * dx + dy * dy + dz * dz)
        nvec = np.array([dx / d, dy / d, dz / d])
        if law == laws.LAW_JCFPM:
            kn = 2.0 * Ec * ri * rj / L
            kb = 0.0
        else:
            kc = np.pi * rmin * rmin * Ec / L
            kn = kc
            kb = 0.0
            if k < nb:
                Rb = lam * rmin
                kn = max(np.pi * Rb * Rb * Eb / L, kc)
                kb = 0.25 * np.pi * Rb ** 4 * Eb / L
        ks = kn / kratio
        kt = 2.0 * kb / kratio
        if mu_r > 0.0 and law != laws.LAW_JCFPM:
            # the contact's rolling spring (mechanisms/rolling.py; no twist): a broken bond gets it too
            rr = ri * rj / L
            kb = max(kb, 2.25 * kc * mu_r * mu_r * rr * rr)
        li = ri + 0.5 * (d - L)
        lj = d - li
        # contact-point displacement delta = u_j - u_i + lj [n]x theta_j + li [n]x theta_i, [n]x the
        # cross-product matrix of n; relative rotation = theta_j - theta_i
        for a in range(3):
            for b in range(12):
                bd[a, b] = 0.0
        for a in range(3):
            bd[a, a] = -1.0
            bd[a, 6 + a] = 1.0
        sk = np.array([[0.0, -nvec[2], nvec[1]], [nvec[2], 0.0, -nvec[0]], [-nvec[1], nvec[0], 0.0]])
        for a in range(3):
            for b in range(3):
                bd[a, 3 + b] = li * sk[a, b]
                bd[a, 9 + b] = lj * sk[a, b]
        for a in range(12):
            for b in range(12):
                ke[a, b] = 0.0
        for a in range(12):
            for b in range(12):
                s = 0.0
                for p in range(3):
                    for q in range(3):
                        nn = nvec[p] * nvec[q]
                        dpq = kn * nn + ks * ((1.0 if p == q else 0.0) - nn)
                        s += bd[p, a] * dpq * bd[q, b]
                ke[a, b] = s
        if kb > 0.0:
            # bending and twist: on the relative rotation, signs (-1, +1) for (theta_i, theta_j)
            for p in range(3):
                for q in range(3):
                    nn = nvec[p] * nvec[q]
                    drot = kt * nn + kb * ((1.0 if p == q else 0.0) - nn)
                    ke[3 + p, 3 + q] += drot
                    ke[9 + p, 9 + q] += drot
                    ke[3 + p, 9 + q] -= drot
                    ke[9 + p, 3 + q] -= drot
        for c in range(6):
            dofs[c] = 6 * i + c
            dofs[6 + c] = 6 * j + c
        for c in range(3):
            scale[c] = 1.0 / np.sqrt(mass[i]); scale[3 + c] = 1.0 / np.sqrt(inertia[i])
            scale[6 + c] = 1.0 / np.sqrt(mass[j]); scale[9 + c] = 1.0 / np.sqrt(inertia[j])
        for a in range(12):
            for b in range(12):
                rows[dofs[a]] += abs(ke[a, b]) * scale[a] * scale[b]
    return rows


def critical_dt(sim, safety=DT_SAFETY):
    """safety x the Gershgorin bound on the stable step 2 / omega_max (see the module's docstring)."""
    par = sim.par
    law = int(par[laws.LAW])
    free = sim.fixmode != 1
    rows = _row_sums(sim.pos, sim.rad, sim.mass, sim.inertia, free, sim.ii.astype(np.int64),
                     sim.jj.astype(np.int64), int(sim.nb), law, par[laws.EC], par[laws.KRATIO], par[laws.EB],
                     par[laws.LAMBDA], par[laws.MU_R])
    rows = rows.reshape(-1, 6)
    # a wall or the pick presses on any particle: its spring (twice a pair's, walls.py) on the translations
    rows[:, :3] += (np.pi * sim.rad * par[laws.EC] / sim.mass)[:, None]
    lam_max = rows[free].max() if free.any() else rows.max()
    return safety * 2.0 / np.sqrt(lam_max)


def scaled_stiffness(sim):
    """M^-1/2 K M^-1/2 of the bonded packing, assembled with scipy (parallel bonds only, contact points in the
    middle of each gap, every particle free): an assembly independent of `_row_sums`, to check it against."""
    import scipy.sparse as sp

    par, r, x = sim.par, sim.rad, sim.pos
    i, j = sim.ii[:sim.nb].astype(int), sim.jj[:sim.nb].astype(int)
    L = r[i] + r[j]
    rmin = np.minimum(r[i], r[j])
    rb = par[laws.LAMBDA] * rmin
    kn = np.maximum(np.pi * rb ** 2 * par[laws.EB] / L, np.pi * rmin ** 2 * par[laws.EC] / L)
    ks = kn / par[laws.KRATIO]
    kb = 0.25 * np.pi * rb ** 4 * par[laws.EB] / L
    kt = 2 * kb / par[laws.KRATIO]
    d = x[j] - x[i]
    dist = np.linalg.norm(d, axis=1)
    n = d / dist[:, None]
    li = r[i] + 0.5 * (dist - L)
    lj = dist - li
    skew = np.zeros((len(i), 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -n[:, 2], n[:, 1], -n[:, 0]
    skew -= skew.transpose(0, 2, 1)
    eye = np.broadcast_to(np.eye(3), (len(i), 3, 3))
    # contact-point displacement and relative rotation in terms of (u_i, theta_i, u_j, theta_j)
    b_disp = np.concatenate([-eye, li[:, None, None] * skew, eye, lj[:, None, None] * skew], axis=2)
    b_rot = np.concatenate([0 * eye, -eye, 0 * eye, eye], axis=2)
    nn = n[:, :, None] * n[:, None, :]
    d_disp = kn[:, None, None] * nn + ks[:, None, None] * (eye - nn)
    d_rot = kt[:, None, None] * nn + kb[:, None, None] * (eye - nn)
    ke = (np.einsum("eai,eab,ebj->eij", b_disp, d_disp, b_disp)
          + np.einsum("eai,eab,ebj->eij", b_rot, d_rot, b_rot))
    dofs = np.concatenate([6 * i[:, None] + np.arange(6), 6 * j[:, None] + np.arange(6)], axis=1)
    size = 6 * sim.n
    k = sp.coo_matrix((ke.ravel(), (np.repeat(dofs, 12, axis=1).ravel(), np.tile(dofs, (1, 12)).ravel())),
                      shape=(size, size)).tocsr()
    m = np.stack([sim.mass] * 3 + [sim.inertia] * 3, axis=1).ravel()
    return sp.diags(1 / np.sqrt(m)) @ k @ sp.diags(1 / np.sqrt(m))


def exact_critical_dt(sim):
    """2 / omega_max of the bonded packing (scipy's eigsh on `scaled_stiffness`): the step that the bound is
    checked against (tests, benchmarks/dem_timestep.py)."""
    from scipy.sparse.linalg import eigsh

    s = scaled_stiffness(sim)
    size = s.shape[0]
    if size <= 600:
        top = np.linalg.eigvalsh(s.toarray())[-1]
    else:
        top = eigsh(s, k=1, which="LA", return_eigenvectors=False)[0]
    return 2 / np.sqrt(top)
