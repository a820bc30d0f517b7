"""Explicit central differences over many steps in one compiled call.

Per step: (1) element loop in parallel: strain, damage update, erosion test, element nodal forces added
into one nodal array per thread (no shared writes); (2) erosion bookkeeping (serial, only over the index
range of the elements that died); (3) pick contact on the pre-selected candidate nodes, into a small array
of its own; (4) node loop in parallel: the sum of the per-thread arrays and the contact force is the
residual, then local damping, v_{n+1/2} = v_{n-1/2} + dt a_n, prescribed velocities,
u_{n+1} = u_n + dt v_{n+1/2}. u is updated only after every force of step n has been computed from u_n
(the update-order trap: the old displacement is used before it is overwritten). Two parallel launches per step.

Speed (see README, Speed): the kernels are compiled with fastmath={"contract"} only, which lets LLVM fuse
a * b + c into one FMA (a round-off change, more accurate if anything; no reassociation, no NaN/Inf
assumptions). Without it numba emits no FMA at all and the element loop is about 1.4x slower.

Mechanisms (femcut/mechanisms/) enter `advance` through two packed arguments, and cost nothing without them:
- `elem` = (eprop, jlist, jblk, jn): each element's crack band and strength factor (Ne, 2; the factor is 1
  without heterogeneity, femcut/heterogeneity.py), the joint elements, the thread block of each, and the
  per-element joint normals (Ne, 4; zero rows off the joints). The element loop skips the joint elements
  (marked for the step), and `joint_elements` steps them with the joint law applied to their stress (joint
  elements only, in parallel by element block; mechanisms/joints.py). Each is computed once per step.
- `bc` = (presc, vpresc, fidx, fval): the prescribed dofs and velocities, and the nodes with a constant
  external force and that force (confinement), added into the force buffers before the integration.
A third, `debris` = (pairs, rest overlaps, tangential displacements, radius, friction), keeps eroded rock
as free masses (femcut/debris.py; friction < 0: off, the default): a node whose last element erodes is
marked DEBRIS, and the pairs' contact forces go into the pick contact's force array.
None adds a branch to the element or integration loops: with FMA contraction a changed control flow in
those loops changes which products fuse, i.e. the bits of every run without mechanisms (a changed fast-path
test moved a coarse indentation's F-max of b by 2.7 %, 2.178 -> 2.120 kN: round-off, amplified by fracture).

Accumulators `acc` (float64, in/out): see the ACC_* indices.
Samples (one row per `sample_every` steps, means over the sample): see the S_* indices.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .contact import apply_contact
from .damage import strain_limit_exceeded, update_stress
from .debris import DEBRIS, debris_contact
from .material import (P_CRUSH_P, P_DCRIT, P_DP_A, P_E, P_ELASTIC, P_HB_M, P_J_COH, P_J_TAN, P_LAMBDA, P_MC_K,
                       P_MU, P_STRAIN_LIMIT)
from .mechanisms.joints import joint_cap

(ACC_T, ACC_ERODED_VOL, ACC_CRACK_T, ACC_CRACK_S, ACC_N_ERODED, ACC_W_PICK, ACC_W_BC, ACC_D_DAMP, ACC_D_FRIC,
 ACC_TRAVEL) = range(10)
N_ACC = 10
(S_T, S_TRAVEL, S_FPX, S_FPY, S_FPZ, S_RX, S_RY, S_RZ, S_ERODED_VOL, S_CRACK_T, S_CRACK_S) = range(11)
N_S = 11


FM = {"contract"}  # FMA contraction only (see the module docstring)
# |H|_F^2 below this: no strain limit (|eps| <= |H| < 0.25) and no inversion (|H|_2 < 1 keeps det(I + H) > 0)
SAFE_H2 = 0.0625
SQRT3 = math.sqrt(3.0)
NODE_CHUNK = 2048  # nodes per chunk of the integration loop (chunks are scheduled dynamically)
# crack bit: the element's volume is in the cut volume already (crushed in place, crushed_keeps_pressure)
COUNTED = 16


@njit(inline="always", cache=True, fastmath=FM)
def displacement_gradient(e, u, kconn, kgrad):
    """H = grad u of element e, row by row, from u_a - u_0 and grad N_1..N_3."""
    i0, i1, i2, i3 = kconn[e, 0], kconn[e, 1], kconn[e, 2], kconn[e, 3]
    ux, uy, uz = u[i0, 0], u[i0, 1], u[i0, 2]
    a0, a1, a2 = u[i1, 0] - ux, u[i1, 1] - uy, u[i1, 2] - uz
    b0, b1, b2 = u[i2, 0] - ux, u[i2, 1] - uy, u[i2, 2] - uz
    c0, c1, c2 = u[i3, 0] - ux, u[i3, 1] - uy, u[i3, 2] - uz
    g10, g11, g12 = kgrad[e, 0], kgrad[e, 1], kgrad[e, 2]
    g20, g21, g22 = kgrad[e, 3], kgrad[e, 4], kgrad[e, 5]
    g30, g31, g32 = kgrad[e, 6], kgrad[e, 7], kgrad[e, 8]
    return (a0 * g10 + b0 * g20 + c0 * g30, a0 * g11 + b0 * g21 + c0 * g31, a0 * g12 + b0 * g22 + c0 * g32,
            a1 * g10 + b1 * g20 + c1 * g30, a1 * g11 + b1 * g21 + c1 * g31, a1 * g12 + b1 * g22 + c1 * g32,
            a2 * g10 + b2 * g20 + c2 * g30, a2 * g11 + b2 * g21 + c2 * g31, a2 * g12 + b2 * g22 + c2 * g32)


@njit(inline="always", cache=True, fastmath=FM)
def add_nodal_forces(e, kconn, kgrad, w, s00, s11, s22, s01, s02, s12, res):
    """Adds -f_a = -V s grad N_a of element e (volume w, stress s) into res."""
    i0, i1, i2, i3 = kconn[e, 0], kconn[e, 1], kconn[e, 2], kconn[e, 3]
    g10, g11, g12 = kgrad[e, 0], kgrad[e, 1], kgrad[e, 2]
    g20, g21, g22 = kgrad[e, 3], kgrad[e, 4], kgrad[e, 5]
    g30, g31, g32 = kgrad[e, 6], kgrad[e, 7], kgrad[e, 8]
    q00, q11, q22, q01, q02, q12 = w * s00, w * s11, w * s22, w * s01, w * s02, w * s12
    f10 = q00 * g10 + q01 * g11 + q02 * g12
    f11 = q01 * g10 + q11 * g11 + q12 * g12
    f12 = q02 * g10 + q12 * g11 + q22 * g12
    f20 = q00 * g20 + q01 * g21 + q02 * g22
    f21 = q01 * g20 + q11 * g21 + q12 * g22
    f22 = q02 * g20 + q12 * g21 + q22 * g22
    f30 = q00 * g30 + q01 * g31 + q02 * g32
    f31 = q01 * g30 + q11 * g31 + q12 * g32
    f32 = q02 * g30 + q12 * g31 + q22 * g32
    res[i1, 0] -= f10
    res[i1, 1] -= f11
    res[i1, 2] -= f12
    res[i2, 0] -= f20
    res[i2, 1] -= f21
    res[i2, 2] -= f22
    res[i3, 0] -= f30
    res[i3, 1] -= f31
    res[i3, 2] -= f32
    res[i0, 0] += f10 + f20 + f30  # f_0 = -(f_1 + f_2 + f_3): grad N_0 = -(grad N_1 + grad N_2 + grad N_3)
    res[i0, 1] += f11 + f21 + f31
    res[i0, 2] += f12 + f22 + f32


@njit(inline="always", cache=True, fastmath=FM)
def elastic_element(e, u, kconn, kgrad, vol, lam, mu, res):
    """Nodal forces of element e with damage switched off (the --elastic runs)."""
    h00, h01, h02, h10, h11, h12, h20, h21, h22 = displacement_gradient(e, u, kconn, kgrad)
    tr = h00 + h11 + h22
    add_nodal_forces(e, kconn, kgrad, vol[e], lam * tr + 2.0 * mu * h00, lam * tr + 2.0 * mu * h11,
                     lam * tr + 2.0 * mu * h22, mu * (h01 + h10), mu * (h02 + h20), mu * (h12 + h21), res)


@njit(cache=True, fastmath=FM)
def elastic_matvec(u, kconn, kgrad, vol, lam, mu, out):
    """out = K u, the internal force of the undamaged mesh: the operator of the static confining preload
    (mechanisms/confinement.py), from the same element routine as the --elastic runs."""
    out[:] = 0.0
    for e in range(kconn.shape[0]):
        elastic_element(e, u, kconn, kgrad, vol, lam, mu, out)
    for n in range(out.shape[0]):
        out[n, 0] = -out[n, 0]
        out[n, 1] = -out[n, 1]
        out[n, 2] = -out[n, 2]


@njit(inline="always", cache=True, fastmath=FM)
def elastic_trial(e, h00, h01, h02, h10, h11, h12, h20, h21, h22, prm, kt, kc, dmt, dmc):
    """(slow, |H|^2, elastic stress s00, s11, s22, s01, s02, s12) of element e from its displacement gradient.

    slow is False when the element is undamaged, far from the strain limit and from inversion, and its stress
    bounds stay below both damage histories: then the damage update would change nothing and the stress is
    the elastic one. Tensile bound: s_1 <= p + sqrt(2/3) |dev s|, as in `update_stress`. Compressive bound,
    tighter than `update_stress`'s: the shear measure m of s_- is at most |s|, and at most
    (a x + sqrt((|s|^2 - x^2/3) / 2)) / (1/sqrt(3) - a) with x = min(I1, 0) (m grows with I1(s_-), which
    is at most x, and with |s_-|, at most |s|). Under a confining pressure every element carries |s| of a
    few MPa but almost no shear; with `update_stress`'s bound |s| / (1 - sqrt(3) a) all of them took the
    slow path (a 5 MPa confined coarse indentation of b: element loop 2.28 against 1.65 ms per step).
    With Hoek-Brown or Mohr-Coulomb (P_HB_M, P_MC_K > 0) the bound is min(|s|, sqrt(2) |dev s|), as in
    `update_stress`."""
    lam, mu = prm[P_LAMBDA], prm[P_MU]
    tr = h00 + h11 + h22
    s00 = lam * tr + 2.0 * mu * h00
    s11 = lam * tr + 2.0 * mu * h11
    s22 = lam * tr + 2.0 * mu * h22
    s01 = mu * (h01 + h10)
    s02 = mu * (h02 + h20)
    s12 = mu * (h12 + h21)
    hf2 = (h00 * h00 + h01 * h01 + h02 * h02 + h10 * h10 + h11 * h11 + h12 * h12
           + h20 * h20 + h21 * h21 + h22 * h22)
    slow = hf2 >= SAFE_H2 or dmt[e] != 0.0 or dmc[e] != 0.0
    if not slow:
        # s_1 <= p + sqrt(2/3) |dev s| and m(s_-) <= |s| / (1 - sqrt(3) a): see update_stress
        p = tr * (lam + 2.0 * mu / 3.0)
        d00, d11, d22 = s00 - p, s11 - p, s22 - p
        sh2 = s01 * s01 + s02 * s02 + s12 * s12
        dev2 = d00 * d00 + d11 * d11 + d22 * d22 + 2.0 * sh2
        norm2 = s00 * s00 + s11 * s11 + s22 * s22 + 2.0 * sh2
        tt = kt[e] * prm[P_E] - p
        tc = kc[e] * prm[P_E]
        slow = tt < 0.0 or (2.0 / 3.0) * dev2 > tt * tt
        if not slow and (prm[P_HB_M] > 0.0 or prm[P_MC_K] > 0.0):
            # Hoek-Brown's and Mohr-Coulomb's measures are at most sc1 - sc3 <= min(|s|, sqrt(2) |dev s|)
            slow = min(norm2, 2.0 * dev2) > (1.0 - 1e-9) * tc * tc
        elif not slow and norm2 > tc * tc:
            a = prm[P_DP_A]
            x = min(3.0 * p, 0.0)
            # the bound is exact in triaxial compression: a margin keeps its round-off on the safe side
            slow = a * x + math.sqrt(max(0.5 * (norm2 - x * x / 3.0), 0.0)) > (1.0 - 1e-9) * tc * (1.0 / SQRT3 - a)
    return slow, hf2, s00, s11, s22, s01, s02, s12


@njit(inline="always", cache=True, fastmath=FM)
def element_stress(e, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack):
    """Strain, damage and erosion test of live element e, damage on (with damage off `element_forces` calls
    `elastic_element` instead).

    Returns (new tensile cracks, new shear cracks, eroded 0/1, volume newly cut, nominal stress s00, s11, s22,
    s01, s02, s12; zero when eroded). The volume is the element's when it erodes, or, with
    crushed_keeps_pressure, when it is crushed in place (d_c reaching d_crit: it stays, but it is cut rock);
    an element is counted once (crack bit COUNTED).

    Fast path: an undamaged element whose stress bounds stay below both damage histories and whose
    displacement gradient is far from the strain limit and from inversion has the elastic stress; the
    damage update (eigenvalues, softening, stress split) runs only where something can change."""
    h00, h01, h02, h10, h11, h12, h20, h21, h22 = displacement_gradient(e, u, kconn, kgrad)
    slow, hf2, s00, s11, s22, s01, s02, s12 = elastic_trial(e, h00, h01, h02, h10, h11, h12, h20, h21, h22, prm,
                                                            kt, kc, dmt, dmc)
    nt = 0
    ns = 0
    dv = 0.0
    if slow:
        eps = (h00, h11, h22, 0.5 * (h01 + h10), 0.5 * (h02 + h20), 0.5 * (h12 + h21))
        cr0 = crack[e]
        st, why = update_stress(e, eps, prm, eprop, kt, kc, dmt, dmc, crack)
        cr1 = crack[e]
        nt = (cr1 & 1) - (cr0 & 1)
        ns = ((cr1 & 2) - (cr0 & 2)) // 2
        if why == 0 and hf2 >= SAFE_H2:  # inversion and the strain limit erode too
            jac = ((1 + h00) * ((1 + h11) * (1 + h22) - h12 * h21) - h01 * (h10 * (1 + h22) - h12 * h20)
                   + h02 * (h10 * h21 - (1 + h11) * h20))
            if jac <= 0.0 or strain_limit_exceeded(eps, prm[P_STRAIN_LIMIT]):
                why = 3
        if why != 0:
            alive[e] = -1  # died this step; node bookkeeping is serial, after the loop
            cause[e] = why
            return nt, ns, 1, 0.0 if (crack[e] & COUNTED) != 0 else vol[e], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if prm[P_CRUSH_P] != 0.0 and (crack[e] & COUNTED) == 0 and dmc[e] >= prm[P_DCRIT]:
            crack[e] |= COUNTED
            dv = vol[e]
        s00 = st[0]
        s11 = st[1]
        s22 = st[2]
        s01 = st[3]
        s02 = st[4]
        s12 = st[5]
    return nt, ns, 0, dv, s00, s11, s22, s01, s02, s12


@njit(inline="always", cache=True, fastmath=FM)
def one_element(e, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack, res):
    """`element_stress`, and the element's nodal forces added into res as -f unless it eroded.
    Returns (new tensile cracks, new shear cracks, eroded 0/1, volume newly cut)."""
    nt, ns, er, dv, s00, s11, s22, s01, s02, s12 = element_stress(e, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt,
                                                                  dmc, alive, cause, crack)
    if er == 0:
        add_nodal_forces(e, kconn, kgrad, vol[e], s00, s11, s22, s01, s02, s12, res)
    return nt, ns, er, dv


@njit(parallel=True, cache=True, fastmath=FM)
def element_forces(u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack, buf, elo, nlo, nhi):
    """Minus the nodal forces of the live elements, summed per node into buf (T, Nn, 3).

    Thread block b runs elements elo[b]:elo[b+1] and adds into its own copy buf[b] of the nodal array
    (no write conflicts, no per-element force array to write and read back). The block touches only nodes
    nlo[b]:nhi[b] (the mesh is renumbered for it), so only that range is cleared here and summed in
    `integrate`. The blocks are balanced by estimated cost in `Simulation` (damaged elements cost more).
    elo is unsigned, and so is the element index: numba wraps negative indices, and with an index of
    unknown sign each of the element's array reads carries a sign test (the elastic loop took 1.84 against
    1.52 ms per step on the benchmark's block).
    Returns counters of what changed in this step and the index range of the elements that died."""
    n_blocks = buf.shape[0]
    new_t = 0
    new_s = 0
    n_erode = 0
    vol_erode = 0.0
    e_min = kconn.shape[0]
    e_max = -1
    elastic = prm[P_ELASTIC] != 0.0
    lam, mu = prm[P_LAMBDA], prm[P_MU]
    for b in prange(n_blocks):  # handed out one at a time: Simulation.run_chunk sets the chunk size to 1
        res = buf[b]
        for n in range(nlo[b], nhi[b]):
            res[n, 0] = 0.0
            res[n, 1] = 0.0
            res[n, 2] = 0.0
        if elastic:  # no damage, no erosion: the lean loop
            for e in range(elo[b], elo[b + 1]):
                if alive[e] == 1:
                    elastic_element(e, u, kconn, kgrad, vol, lam, mu, res)
            continue
        for e in range(elo[b], elo[b + 1]):
            if alive[e] == 1:
                nt, ns, er, dv = one_element(e, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause,
                                             crack, res)
                new_t += nt
                new_s += ns
                vol_erode += dv
                if er:
                    n_erode += 1
                    e_min = min(e_min, np.int64(e))  # int64: mixed with uint64 numba would give a float
                    e_max = max(e_max, np.int64(e))
    return new_t, new_s, n_erode, vol_erode, e_min, e_max


JOINT_PASS = 2  # `alive` of a live joint element during a step: the element loop leaves it to `joint_elements`


@njit(parallel=True, cache=True, fastmath=FM)
def joint_elements(jlist, jblk, jn, u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive, cause, crack, buf):
    """The joint elements' step: `element_stress`, the joint law on that stress (mechanisms/joints.py), and the
    nodal forces of the capped stress into the force buffer of the element's thread block.

    `advance` marks the live joint elements JOINT_PASS before the element loop, which then skips them (its
    `alive == 1` test, so the loop itself is the same code with or without joints), and this pass sets them
    live again, or dead (-1) if they eroded. The joint list is sorted by element and the thread blocks are
    element ranges, so each block's joints are one run: the runs go to threads whole, and each writes only its
    own block's buffer. Returns what `element_forces` returns, for the joint elements."""
    n = jlist.shape[0]
    starts = np.empty(n + 1, np.int64)
    g = 0
    for j in range(n):
        if j == 0 or jblk[j] != jblk[j - 1]:
            starts[g] = j
            g += 1
    starts[g] = n
    new_t = 0
    new_s = 0
    n_erode = 0
    vol_erode = 0.0
    e_min = kconn.shape[0]
    e_max = -1
    for k in prange(g):
        for j in range(starts[k], starts[k + 1]):
            e = jlist[j]
            if alive[e] != JOINT_PASS:
                continue
            alive[e] = 1
            nt, ns, er, dv, s00, s11, s22, s01, s02, s12 = element_stress(e, u, kconn, kgrad, vol, eprop, prm, kt, kc,
                                                                          dmt, dmc, alive, cause, crack)
            vol_erode += dv
            if er:
                new_t += nt
                new_s += ns
                n_erode += 1
                e_min = min(e_min, e)
                e_max = max(e_max, e)
                continue
            cr0 = crack[e]
            sc = joint_cap(e, s00, s11, s22, s01, s02, s12, jn, prm[P_J_TAN], prm[P_J_COH], crack)
            cr1 = crack[e]
            new_t += nt + (cr1 & 1) - (cr0 & 1)
            new_s += ns + ((cr1 & 2) - (cr0 & 2)) // 2
            add_nodal_forces(e, kconn, kgrad, vol[e], sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], buf[jblk[j]])
    return new_t, new_s, n_erode, vol_erode, e_min, e_max


@njit(cache=True)
def summed_force(buf, nlo, nhi, bfirst, bend, n):
    """Sum of the block copies that cover node n, all three components in one pass over the blocks (a
    separate function: numba's parfor pass fails on a nested accumulation loop inside the prange body)."""
    r0 = 0.0
    r1 = 0.0
    r2 = 0.0
    for b in range(bfirst[n], bend[n]):
        if nlo[b] <= n < nhi[b]:
            r0 += buf[b, n, 0]
            r1 += buf[b, n, 1]
            r2 += buf[b, n, 2]
    return r0, r1, r2


@njit(parallel=True, cache=True, fastmath=FM)
def integrate(u, v, buf, nlo, nhi, bfirst, bend, cforce, cslot, res, inv_mass, node_live, presc, vpresc, ramp,
              damping, dt):
    """res = sum of the per-block force copies + contact; damped velocity and displacement update.

    Returns (boundary work, damping dissipation) of the step."""
    nn = u.shape[0]
    single = buf.shape[0] == 1  # one block: its buffer is the sum (saves about a quarter of this loop)
    w_bc = 0.0
    d_damp = 0.0
    for c in prange((nn + NODE_CHUNK - 1) // NODE_CHUNK):  # chunks of nodes, handed out dynamically
        for n in range(c * NODE_CHUNK, min(nn, (c + 1) * NODE_CHUNK)):
            # Branch-free where the branch is unpredictable: the sign of v flips all over the mesh, and
            # as branches the damping terms cost half of this loop (0.48 against 0.22 ms on 18,954 nodes).
            # A node of no live element keeps no force and no velocity.
            live = node_live[n] != 0
            j = cslot[n]
            im = inv_mass[n]
            if single:
                rs = (buf[0, n, 0], buf[0, n, 1], buf[0, n, 2])
            else:
                rs = summed_force(buf, nlo, nhi, bfirst, bend, n)
            for i in range(3):
                r = rs[i]
                if j >= 0:
                    r += cforce[j, i]
                r = r if live else 0.0
                res[n, i] = r
                vo = v[n, i]
                moving = (vo > 0.0) - (vo < 0.0)  # sign of v: local damping opposes the motion
                fd = damping * abs(r)
                vn = vo + dt * (r - fd * moving) * im
                if presc[n, i] != 0:
                    vn = vpresc[n, i] * ramp
                    w_bc -= r * vn * dt  # the support applies -r to keep the prescribed motion
                else:
                    d_damp += fd * abs(vn) * dt * abs(moving)
                vn = vn if live else 0.0
                v[n, i] = vn
                u[n, i] += dt * vn
    return w_bc, d_damp


@njit(cache=True)
def advance(n_steps, sample_every, dt, ramp_time, x_ref, u, v, mass, inv_mass, kconn, kgrad, vol, elem, prm,
            kt, kc, dmt, dmc, alive, cause, crack, node_live,
            bc, group, damping, pk, pick_v, cand, cslot, kpen, buf, elo, nlo, nhi, bfirst, bend, res,
            samples, acc, debris):
    """Run n_steps steps; returns the number of sample rows written."""
    eprop, jlist, jblk, jn = elem
    presc, vpresc, fidx, fval = bc
    pairs, rest, shear, radius, debris_mu = debris
    keep_debris = debris_mu >= 0.0
    cout = np.zeros(4)
    cforce = np.zeros((max(1, cand.shape[0]), 3))
    n_rows = 0
    sum_f = np.zeros(3)
    sum_r = np.zeros(3)
    k_in_sample = 0
    for step in range(n_steps):
        t = acc[ACC_T]
        ramp = 1.0 if ramp_time <= 0.0 else min(1.0, t / ramp_time)
        joints = jlist.shape[0] > 0
        if joints:
            for j in range(jlist.shape[0]):
                if alive[jlist[j]] == 1:
                    alive[jlist[j]] = JOINT_PASS
        nt, ns, ner, ver, e_min, e_max = element_forces(u, kconn, kgrad, vol, eprop, prm, kt, kc, dmt, dmc, alive,
                                                        cause, crack, buf, elo, nlo, nhi)
        if joints:
            jt, js, jer, jver, je_min, je_max = joint_elements(jlist, jblk, jn, u, kconn, kgrad, vol, eprop, prm, kt,
                                                               kc, dmt, dmc, alive, cause, crack, buf)
            nt += jt
            ns += js
            ner += jer
            ver += jver
            e_min = min(e_min, je_min)
            e_max = max(e_max, je_max)
        for k in range(fidx.shape[0]):  # constant external forces, into a block copy that covers the node
            n = fidx[k]
            for b in range(bfirst[n], bend[n]):
                if nlo[b] <= n < nhi[b]:
                    for i in range(3):
                        buf[b, n, i] += fval[k, i]
                    break
        acc[ACC_CRACK_T] += nt
        acc[ACC_CRACK_S] += ns
        acc[ACC_ERODED_VOL] += ver  # eroded, or crushed in place (crushed_keeps_pressure)
        if ner > 0:
            acc[ACC_N_ERODED] += ner
            for e in range(e_min, e_max + 1):
                if alive[e] == -1:
                    alive[e] = 0
                    for a in range(4):
                        n = kconn[e, a]
                        node_live[n] -= 1
                        if keep_debris and node_live[n] == 0:
                            node_live[n] = DEBRIS
        for i in range(3):
            pk[9 + i] = pick_v[i] * ramp
        if cand.shape[0] > 0:
            apply_contact(cand, x_ref, u, v, mass, node_live, kpen, pk, dt, cforce, cout)
            acc[ACC_D_FRIC] += cout[3]
            if pairs.shape[0] > 0:
                acc[ACC_D_FRIC] += debris_contact(pairs, rest, shear, radius, debris_mu, x_ref, u, v, mass,
                                                  node_live, dt, cslot, cforce)
            acc[ACC_W_PICK] -= (cout[0] * pk[9] + cout[1] * pk[10] + cout[2] * pk[11]) * dt
            for i in range(3):
                sum_f[i] += cout[i]
        w_bc, d_damp = integrate(u, v, buf, nlo, nhi, bfirst, bend, cforce, cslot, res, inv_mass, node_live, presc,
                                 vpresc, ramp, damping, dt)
        for j in range(group.shape[0]):
            g = group[j]
            for i in range(3):
                sum_r[i] -= res[g, i]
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
