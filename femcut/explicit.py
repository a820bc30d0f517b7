"""Explicit central differences over many steps in one compiled call.

Per step: (1) element loop in parallel: strain, damage update, erosion test, element nodal forces added
into one nodal array per thread (no shared writes); (2) node loop in parallel: sum of those arrays into
the residual; (3) pick contact on the pre-selected candidate nodes; (4) node loop: local damping,
v_{n+1/2} = v_{n-1/2} + dt a_n, prescribed velocities, u_{n+1} = u_n + dt v_{n+1/2}. u is updated only
after every force of step n has been computed from u_n (the update-order trap of DESIGN.md section 5).

Accumulators `acc` (float64, in/out): see the ACC_* indices.
Samples (one row per `sample_every` steps, means over the sample): see the S_* indices.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import apply_contact
from .damage import strain_limit_exceeded, update_stress
from .material import P_ELASTIC, P_STRAIN_LIMIT

(ACC_T, ACC_ERODED_VOL, ACC_CRACK_T, ACC_CRACK_S, ACC_N_ERODED, ACC_W_PICK, ACC_W_BC, ACC_D_DAMP, ACC_D_FRIC,
 ACC_TRAVEL) = range(10)
N_ACC = 10
(S_T, S_TRAVEL, S_FPX, S_FPY, S_FPZ, S_RX, S_RY, S_RZ, S_ERODED_VOL, S_CRACK_T, S_CRACK_S) = range(11)
N_S = 11


@njit(inline="always", cache=True)
def one_element(e, u, conn, grad, vol, band, prm, kt, kc, dmt, dmc, alive, cause, crack, res):
    """Strain, damage, erosion test and nodal forces (added into res as -f) of live element e.

    Returns (new tensile cracks, new shear cracks, eroded 0/1)."""
    h00 = h01 = h02 = h10 = h11 = h12 = h20 = h21 = h22 = 0.0
    for a in range(4):
        n = conn[e, a]
        g0, g1, g2 = grad[e, a, 0], grad[e, a, 1], grad[e, a, 2]
        u0, u1, u2 = u[n, 0], u[n, 1], u[n, 2]
        h00 += u0 * g0
        h01 += u0 * g1
        h02 += u0 * g2
        h10 += u1 * g0
        h11 += u1 * g1
        h12 += u1 * g2
        h20 += u2 * g0
        h21 += u2 * g1
        h22 += u2 * g2
    eps = (h00, h11, h22, 0.5 * (h01 + h10), 0.5 * (h02 + h20), 0.5 * (h12 + h21))
    c0 = crack[e]
    s, why = update_stress(e, eps, prm, band, kt, kc, dmt, dmc, crack)
    c1 = crack[e]
    nt = (c1 & 1) - (c0 & 1)
    ns = ((c1 & 2) - (c0 & 2)) // 2
    if why == 0 and prm[P_ELASTIC] == 0.0:  # not elastic: inversion and the strain limit erode too
        jac = ((1 + h00) * ((1 + h11) * (1 + h22) - h12 * h21) - h01 * (h10 * (1 + h22) - h12 * h20)
               + h02 * (h10 * h21 - (1 + h11) * h20))
        if jac <= 0.0 or strain_limit_exceeded(eps, prm[P_STRAIN_LIMIT]):
            why = 3
    if why != 0:
        alive[e] = -1  # died this step; node bookkeeping is serial, after the loop
        cause[e] = why
        return nt, ns, 1
    w = vol[e]
    for a in range(4):
        g0, g1, g2 = grad[e, a, 0], grad[e, a, 1], grad[e, a, 2]
        n = conn[e, a]
        res[n, 0] -= w * (s[0] * g0 + s[3] * g1 + s[4] * g2)
        res[n, 1] -= w * (s[3] * g0 + s[1] * g1 + s[5] * g2)
        res[n, 2] -= w * (s[4] * g0 + s[5] * g1 + s[2] * g2)
    return nt, ns, 0


@njit(parallel=True, cache=True)
def element_forces(u, conn, grad, vol, band, prm, kt, kc, dmt, dmc, alive, cause, crack, buf):
    """Minus the nodal forces of the live elements, summed per node into buf (T, Nn, 3).

    The elements are split into T contiguous blocks, one per thread, each adding into its own copy of
    the nodal array (no write conflicts, no per-element force array to write and read back); the T copies
    are summed afterwards (`reduce_residual`). Returns counters of what changed in this step.
    """
    ne = conn.shape[0]
    n_blocks = buf.shape[0]
    new_t = 0
    new_s = 0
    n_erode = 0
    vol_erode = 0.0
    for b in prange(n_blocks):
        res = buf[b]
        res[:, :] = 0.0
        for e in range(b * ne // n_blocks, (b + 1) * ne // n_blocks):
            if alive[e] == 1:
                nt, ns, er = one_element(e, u, conn, grad, vol, band, prm, kt, kc, dmt, dmc, alive, cause, crack,
                                         res)
                new_t += nt
                new_s += ns
                if er:
                    n_erode += 1
                    vol_erode += vol[e]
    return new_t, new_s, n_erode, vol_erode


@njit(parallel=True, cache=True)
def reduce_residual(buf, res):
    """res = sum of the per-thread copies (res = -f_int)."""
    nn = res.shape[0]
    for n in prange(nn):
        for i in range(3):
            r = 0.0
            for b in range(buf.shape[0]):
                r += buf[b, n, i]
            res[n, i] = r


@njit(parallel=True, cache=True)
def integrate(u, v, res, inv_mass, node_live, presc, vpresc, ramp, damping, dt):
    """Damped velocity and displacement update; returns (boundary work, damping dissipation) of the step."""
    nn = u.shape[0]
    w_bc = 0.0
    d_damp = 0.0
    for n in prange(nn):
        if node_live[n] == 0:
            v[n, 0] = 0.0
            v[n, 1] = 0.0
            v[n, 2] = 0.0
            continue
        for i in range(3):
            r = res[n, i]
            if presc[n, i] != 0:
                vn = vpresc[n, i] * ramp
                w_bc -= r * vn * dt  # the support applies -r to keep the prescribed motion
                v[n, i] = vn
            else:
                vo = v[n, i]
                fd = damping * abs(r)
                if vo > 0.0:
                    r -= fd
                elif vo < 0.0:
                    r += fd
                vn = vo + dt * r * inv_mass[n]
                if vo != 0.0:
                    d_damp += fd * abs(vn) * dt
                v[n, i] = vn
            u[n, i] += dt * v[n, i]
    return w_bc, d_damp


@njit(cache=True)
def advance(n_steps, sample_every, dt, ramp_time, x_ref, u, v, mass, inv_mass, conn, grad, vol, band, prm,
            kt, kc, dmt, dmc, alive, cause, crack, node_live,
            presc, vpresc, group, damping, pk, pick_v, cand, kpen, buf, res, samples, acc):
    """Run n_steps steps; returns the number of sample rows written."""
    cout = np.zeros(4)
    n_rows = 0
    sum_f = np.zeros(3)
    sum_r = np.zeros(3)
    k_in_sample = 0
    for step in range(n_steps):
        t = acc[ACC_T]
        ramp = 1.0 if ramp_time <= 0.0 else min(1.0, t / ramp_time)
        nt, ns, ner, ver = element_forces(u, conn, grad, vol, band, prm, kt, kc, dmt, dmc, alive, cause,
                                crack, buf)
        acc[ACC_CRACK_T] += nt
        acc[ACC_CRACK_S] += ns
        if ner > 0:
            acc[ACC_N_ERODED] += ner
            acc[ACC_ERODED_VOL] += ver
            for e in range(conn.shape[0]):
                if alive[e] == -1:
                    alive[e] = 0
                    for a in range(4):
                        node_live[conn[e, a]] -= 1
        reduce_residual(buf, res)
        for i in range(3):
            pk[9 + i] = pick_v[i] * ramp
        if cand.shape[0] > 0:
            apply_contact(cand, x_ref, u, v, mass, node_live, kpen, pk, dt, res, cout)
            acc[ACC_D_FRIC] += cout[3]
            acc[ACC_W_PICK] -= (cout[0] * pk[9] + cout[1] * pk[10] + cout[2] * pk[11]) * dt
            for i in range(3):
                sum_f[i] += cout[i]
        for j in range(group.shape[0]):
            g = group[j]
            for i in range(3):
                sum_r[i] -= res[g, i]
        w_bc, d_damp = integrate(u, v, res, inv_mass, node_live, presc, vpresc, ramp, damping, dt)
        acc[ACC_W_BC] += w_bc
        acc[ACC_D_DAMP] += d_damp
        speed = math.sqrt(pk[9] ** 2 + pk[10] ** 2 + pk[11] ** 2)
        for i in range(3):
            pk[i] += pk[9 + i] * dt
        acc[ACC_TRAVEL] += speed * dt
        acc[ACC_T] = t + dt
        k_in_sample += 1
        if k_in_sample == sample_every:
            row = samples[n_rows]
            row[S_T] = acc[ACC_T]
            row[S_TRAVEL] = acc[ACC_TRAVEL]
            for i in range(3):
                row[S_FPX + i] = sum_f[i] / k_in_sample
                row[S_RX + i] = sum_r[i] / k_in_sample
                sum_f[i] = 0.0
                sum_r[i] = 0.0
            row[S_ERODED_VOL] = acc[ACC_ERODED_VOL]
            row[S_CRACK_T] = acc[ACC_CRACK_T]
            row[S_CRACK_S] = acc[ACC_CRACK_S]
            n_rows += 1
            k_in_sample = 0
    return n_rows


@njit(parallel=True, cache=True)
def stored_energy(u, conn, grad, vol, prm, dmt, dmc, alive):
    """Secant stored energy sum 0.5 (1 - d) s_eff : eps V (exact for the elastic case, d_t = d_c)."""
    lam, mu = prm[0], prm[1]
    ne = conn.shape[0]
    tot = 0.0
    for e in prange(ne):
        if alive[e] != 1:
            continue
        h = np.zeros((3, 3))
        for a in range(4):
            n = conn[e, a]
            for i in range(3):
                for j in range(3):
                    h[i, j] += u[n, i] * grad[e, a, j]
        eps = 0.5 * (h + h.T)
        tr = eps[0, 0] + eps[1, 1] + eps[2, 2]
        w = 0.5 * (lam * tr * tr + 2.0 * mu * np.sum(eps * eps))
        tot += (1.0 - max(dmt[e], dmc[e])) * w * vol[e]
    return tot
