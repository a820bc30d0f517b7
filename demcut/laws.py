"""Pair interaction laws (numba): parallel bond, linear frictional contact, and a JCFpm-equivalent
bond used only by the YADE benchmark. One call evaluates every interaction of one time step.

Conventions: n is the unit vector from i to j; every stored force/moment is the one acting ON i
(j gets the opposite force). Forces and torques are added straight into per-particle buffers
fbuf[chunk, particle, 0:6] (force, torque): the interactions are split into a few contiguous chunks
(one per thread), each chunk owns one buffer, so the threaded loop has no write races and no
per-interaction force arrays have to be written and read back. The integrator sums the buffers.
Interaction kinds: 0 intact bond, 1 broken bond (now an ordinary frictional contact; the pair stays
in the bond list so it never also enters the contact list: no double counting), 2 contact pair from
the neighbour list.
"""
import numpy as np
from numba import njit, prange

from .twins import serial_and_parallel
from .mechanisms.softening import failure_index, ductility, damage_at
from .mechanisms.rolling import rolling_stiffness, rolling_moment, rolling_energy
from .mechanisms.contact_damping import dashpot
from .mechanisms import flat_joint     # plain calls, not inlined: inlined, their -= confuse numba's reductions

# indices into the law-parameter vector `par`
# GF: the bonds' fracture energy per unit bond area (mechanisms/softening.py), 0 for brittle bonds
# MU_R: the contacts' rolling resistance mu_r (mechanisms/rolling.py), 0 for none
# ZETA: the grains' normal dashpot, a ratio of critical damping (mechanisms/contact_damping.py), 0 for none
LAW, EC, KRATIO, MU, EB, LAMBDA, BETA, TANPHI_B, DAMP, ELASTIC, MU_J, NJX, NJY, NJZ, GF, MU_R, ZETA = range(17)
NPAR = 17
LAW_PARALLEL_BOND = 0
LAW_JCFPM = 1
# flat-joint bonds (mechanisms/flat_joint.py): contacts and broken bonds as the parallel-bond law's
LAW_FLAT_JOINT = 2
INTACT, BROKEN, CONTACT = 0, 1, 2
# crack_type: 1 tensile crack, 2 shear crack, 3 joint contact (mechanisms/joints.py: friction par[MU_J]
# instead of par[MU]). A joint contact is a smooth joint: normal along the joint's normal par[NJX:NJZ+1],
# closure measured from the pair's separation along that normal at bonding, stored in crack_pos[k, 0]
TENSILE, SHEAR, JOINT = 1, 2, 3


@njit(cache=True, inline="always", error_model="numpy")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always", error_model="numpy")
def _bond_energy(Fn, smag, bmag, tw, knb, ksb, A, I, J):
    """(energy a softening bond loses with its stiffness: shear, bending, twist and a tensile normal part;
    energy of a compressive normal force, which it keeps whole), undamaged."""
    wt = 0.5 * smag * smag / (ksb * A) + 0.5 * bmag * bmag / (knb * I) + 0.5 * tw * tw / (ksb * J)
    wn = 0.5 * Fn * Fn / (knb * A)
    if Fn > 0.0:
        return wt + wn, 0.0
    return wt, wn


def interaction_forces(pos, vel, angvel, rad, mass, inter, fbuf, chunks, par, step, dt):
    """Evaluate all interactions for one step, adding forces and torques into fbuf[t] for the
    interactions of chunk t (chunks[t] = bond range lo, hi, contact range lo, hi). inter: the
    interaction arrays in the order of Simulation.INTER. Returns (tensile breaks, shear breaks,
    friction dissipation, energy released by breaking and softening bonds, energy the grains' dashpots
    dissipated)."""
    (ii, jj, kind, d0, nprev, fs, mb, mt, sig_t, coh, broken_step, crack_type, crack_pos, damage, flat_frame,
     flat_bonded) = inter
    law = int(par[LAW])
    Ec = par[EC]
    kratio = par[KRATIO]
    mu = par[MU]
    Eb = par[EB]
    lam = par[LAMBDA]
    beta = par[BETA]
    tanphi = par[TANPHI_B]
    elastic = par[ELASTIC] > 0.5
    muj = par[MU_J]
    gf = par[GF]
    mu_r = par[MU_R]
    damping_ratio = par[ZETA]
    n_flat = np.uint64(len(flat_frame))
    n_t = 0
    n_s = 0
    fric = 0.0
    e_break = 0.0
    e_visc = 0.0
    for t in prange(len(chunks)):
        for part in range(2):
            # unsigned indices: numba wraps negative indices, so with a signed index of unknown sign every
            # array access carries a sign test (about 25 per interaction)
            for k in range(np.uint64(chunks[t, 2 * part]), np.uint64(chunks[t, 2 * part + 1])):
                i = np.uint64(ii[k])
                j = np.uint64(jj[k])
                ri = rad[i]
                rj = rad[j]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                dz = pos[j, 2] - pos[i, 2]
                d = np.sqrt(dx * dx + dy * dy + dz * dz)
                L = ri + rj
                kd = kind[k]
                if kd != INTACT and crack_type[k] == JOINT:
                    # smooth joint (Mas Ivars et al. 2011, translational part): the pair slides along the joint
                    # plane instead of riding over the other grain, so the joint is as rough as its plane
                    gx = par[NJX]; gy = par[NJY]; gz = par[NJZ]
                    gn = dx * gx + dy * gy + dz * gz
                    if gn < 0.0:
                        gn = -gn; gx = -gx; gy = -gy; gz = -gz
                    ovj = crack_pos[k, 0] - gn
                    lx = dx - gn * gx; ly = dy - gn * gy; lz = dz - gn * gz
                    if ovj <= 0.0 or lx * lx + ly * ly + lz * lz >= L * L:
                        # open (no tensile strength), or slid past each other
                        if fs[k, 0] != 0.0 or fs[k, 1] != 0.0 or fs[k, 2] != 0.0:
                            fs[k, 0] = 0.0; fs[k, 1] = 0.0; fs[k, 2] = 0.0
                        continue
                    rmj = min(ri, rj)
                    knj = np.pi * rmj * rmj * Ec / L
                    ksj = knj / kratio
                    rvx = vel[j, 0] - vel[i, 0]; rvy = vel[j, 1] - vel[i, 1]; rvz = vel[j, 2] - vel[i, 2]
                    rvn = rvx * gx + rvy * gy + rvz * gz
                    sx = fs[k, 0]; sy = fs[k, 1]; sz = fs[k, 2]
                    proj = sx * gx + sy * gy + sz * gz
                    sx += ksj * (rvx - rvn * gx) * dt - proj * gx
                    sy += ksj * (rvy - rvn * gy) * dt - proj * gy
                    sz += ksj * (rvz - rvn * gz) * dt - proj * gz
                    Fj = knj * ovj
                    fmaxj = muj * Fj + coh[k]
                    smj = np.sqrt(sx * sx + sy * sy + sz * sz)
                    if smj > fmaxj:
                        # Mohr-Coulomb slip on the plane, c + sigma_n tan(phi_j) fully mobilised (perfectly
                        # plastic, as Jaeger's plane of weakness assumes): the cohesion is kept
                        fric += (smj - fmaxj) * fmaxj / ksj
                        scj = fmaxj / smj
                        sx *= scj; sy *= scj; sz *= scj
                    fs[k, 0] = sx; fs[k, 1] = sy; fs[k, 2] = sz
                    fx = -Fj * gx + sx; fy = -Fj * gy + sy; fz = -Fj * gz + sz
                    # through the centres: no torque
                    fbuf[t, i, 0] += fx; fbuf[t, i, 1] += fy; fbuf[t, i, 2] += fz
                    fbuf[t, j, 0] -= fx; fbuf[t, j, 1] -= fy; fbuf[t, j, 2] -= fz
                    continue
                # contact reference distance: a pair that was bonded while overlapping (packing overlaps are
                # locked in, not relaxed away) touches force-free at its bonding distance, so a breaking
                # bond does not release the packing's stored overlap as a spurious explosion
                Lc = L
                if d0[k] > 0.0 and d0[k] < L:
                    Lc = d0[k]
                # a flat-joint bond's interface, intact or broken, until its grains part (mechanisms/flat_joint.py)
                flat = law == LAW_FLAT_JOINT and k < n_flat and flat_bonded[k, 0] >= 0
                if kd != INTACT and d >= Lc and not flat:
                    # separated contact: no force, history forgotten. (The stored normal only serves to rotate
                    # the shear history, which is zero now, so it needs no update until the pair touches.)
                    if fs[k, 0] != 0.0 or fs[k, 1] != 0.0 or fs[k, 2] != 0.0:
                        fs[k, 0] = 0.0; fs[k, 1] = 0.0; fs[k, 2] = 0.0
                    if mu_r > 0.0:
                        mb[k, 0] = 0.0; mb[k, 1] = 0.0; mb[k, 2] = 0.0
                    continue
                inv_d = 1.0 / d
                nx = dx * inv_d
                ny = dy * inv_d
                nz = dz * inv_d
                # rotate the stored shear force (and bending moment) with the contact plane: tilt of the normal
                # and spin about it (the usual incremental-history rule)
                ox, oy, oz = _cross(nprev[k, 0], nprev[k, 1], nprev[k, 2], nx, ny, nz)
                sp = 0.5 * dt * ((angvel[i, 0] + angvel[j, 0]) * nx + (angvel[i, 1] + angvel[j, 1]) * ny
                                 + (angvel[i, 2] + angvel[j, 2]) * nz)
                ax = ox + sp * nx
                ay = oy + sp * ny
                az = oz + sp * nz
                c0, c1, c2 = _cross(fs[k, 0], fs[k, 1], fs[k, 2], ax, ay, az)
                sx = fs[k, 0] - c0
                sy = fs[k, 1] - c1
                sz = fs[k, 2] - c2
                proj = sx * nx + sy * ny + sz * nz
                sx -= proj * nx; sy -= proj * ny; sz -= proj * nz
                nprev[k, 0] = nx; nprev[k, 1] = ny; nprev[k, 2] = nz
                rmin = min(ri, rj)
                if law == LAW_JCFPM:
                    # lever arms: plain radii for the relative velocity, r - overlap/2 for torques
                    li = ri; lj = rj
                    vf = L * inv_d
                else:
                    # contact point in the middle of the gap (bond) or of the overlap (contact)
                    li = ri + 0.5 * (d - L); lj = d - li
                    vf = 1.0
                # relative velocity of j's contact point w.r.t. i's:
                #   vj + wj x (-lj n) - vi - wi x (li n)
                w1, w2, w3 = _cross(angvel[j, 0], angvel[j, 1], angvel[j, 2], nx, ny, nz)
                u1, u2, u3 = _cross(angvel[i, 0], angvel[i, 1], angvel[i, 2], nx, ny, nz)
                rvx = vf * (vel[j, 0] - vel[i, 0]) - lj * w1 - li * u1
                rvy = vf * (vel[j, 1] - vel[i, 1]) - lj * w2 - li * u2
                rvz = vf * (vel[j, 2] - vel[i, 2]) - lj * w3 - li * u3
                rvn = rvx * nx + rvy * ny + rvz * nz
                tx = (rvx - rvn * nx) * dt
                ty = (rvy - rvn * ny) * dt
                tz = (rvz - rvn * nz) * dt
                fnx = 0.0; fny = 0.0; fnz = 0.0
                mx = 0.0; my = 0.0; mz = 0.0
                broke = 0
                # share of its trial forces a softening bond carries (softening.py); the stored shear force
                # and moments stay the trial ones
                keep = 1.0
                if kd == INTACT and law == LAW_PARALLEL_BOND:
                    Rb = lam * rmin
                    A = np.pi * Rb * Rb
                    I = 0.25 * np.pi * Rb ** 4
                    J = 2.0 * I
                    knb = Eb / L
                    ksb = knb / kratio
                    sx += ksb * A * tx; sy += ksb * A * ty; sz += ksb * A * tz
                    Fn = knb * A * (d - d0[k])              # tension positive; on i: +Fn n
                    # relative rotation increment split into twist (about n) and bending
                    wrx = (angvel[j, 0] - angvel[i, 0]) * dt
                    wry = (angvel[j, 1] - angvel[i, 1]) * dt
                    wrz = (angvel[j, 2] - angvel[i, 2]) * dt
                    wtw = wrx * nx + wry * ny + wrz * nz
                    b0, b1, b2 = _cross(mb[k, 0], mb[k, 1], mb[k, 2], ax, ay, az)
                    bx = mb[k, 0] - b0; by = mb[k, 1] - b1; bz = mb[k, 2] - b2
                    bp = bx * nx + by * ny + bz * nz
                    bx += knb * I * (wrx - wtw * nx) - bp * nx
                    by += knb * I * (wry - wtw * ny) - bp * ny
                    bz += knb * I * (wrz - wtw * nz) - bp * nz
                    tw = mt[k] + ksb * J * wtw
                    smag = np.sqrt(sx * sx + sy * sy + sz * sz)
                    bmag = np.sqrt(bx * bx + by * by + bz * bz)
                    sigma = Fn / A + beta * bmag * Rb / I
                    tau = smag / A + beta * abs(tw) * Rb / J
                    if not elastic:
                        if gf > 0.0:
                            zeta, mode = failure_index(sigma, tau, Fn / A, sig_t[k], coh[k], tanphi)
                            mu_d = ductility(gf, Eb, sig_t[k], L)
                            if zeta >= mu_d:
                                broke = mode
                            else:
                                dn = damage_at(zeta, mu_d)
                                if dn > damage[k]:
                                    # the energy the bond's softening takes: dD x its undamaged energy (the
                                    # tensile normal part only: compression is carried whole)
                                    w, _ = _bond_energy(Fn, smag, bmag, tw, knb, ksb, A, I, J)
                                    e_break += (dn - damage[k]) * w
                                    damage[k] = dn
                                keep = 1.0 - damage[k]
                        elif sigma >= sig_t[k]:
                            broke = TENSILE
                        elif tau >= coh[k] - (Fn / A) * tanphi:
                            broke = SHEAR
                    if broke == 0:
                        fk = Fn * keep if Fn > 0.0 else Fn
                        fnx = fk * nx; fny = fk * ny; fnz = fk * nz
                        mb[k, 0] = bx; mb[k, 1] = by; mb[k, 2] = bz
                        mt[k] = tw
                        mx = keep * (bx + tw * nx); my = keep * (by + tw * ny); mz = keep * (bz + tw * nz)
                        if damping_ratio > 0.0:
                            fd, pw = dashpot(damping_ratio, knb * A, mass[i], mass[j], rvn, -1.0)
                            fnx += fd * nx; fny += fd * ny; fnz += fd * nz
                            e_visc += pw * dt
                    else:
                        wt, wn = _bond_energy(Fn, smag, bmag, tw, knb, ksb, A, I, J)
                        # what the bond still stores is released (its softening took the rest already)
                        e_break += (1.0 - damage[k]) * wt + wn
                        damage[k] = 0.0
                        mb[k, 0] = 0.0; mb[k, 1] = 0.0; mb[k, 2] = 0.0
                        mt[k] = 0.0
                        # the contact that replaces it starts without shear history
                        sx = 0.0; sy = 0.0; sz = 0.0
                elif flat:
                    Rb = lam * rmin
                    A = np.pi * Rb * Rb
                    J = 0.5 * np.pi * Rb ** 4
                    knb = Eb / L
                    ksb = knb / kratio
                    sx += ksb * A * tx; sy += ksb * A * ty; sz += ksb * A * tz
                    wrx = (angvel[j, 0] - angvel[i, 0]) * dt
                    wry = (angvel[j, 1] - angvel[i, 1]) * dt
                    wrz = (angvel[j, 2] - angvel[i, 2]) * dt
                    flat_joint.turn(k, flat_frame, nx, ny, nz, ax, ay, az, wrx, wry, wrz, Rb)
                    Fn, bx, by, bz, released, n_bonded, capacity, squeeze, n_open = flat_joint.forces(
                        k, flat_frame, flat_bonded, nx, ny, nz, d - d0[k], Rb, knb, sig_t[k], coh[k], tanphi, mu,
                        elastic, False)
                    e_break += released
                    smag = np.sqrt(sx * sx + sy * sy + sz * sz)
                    tw = 0.0
                    if kd == INTACT:
                        tw = mt[k] + ksb * J * (wrx * nx + wry * ny + wrz * nz)
                        if not elastic:
                            if n_bonded == 0:
                                broke = TENSILE
                            elif smag + 2.0 * abs(tw) / Rb > capacity:
                                # the shear stress smag / A + |tw| R_b / J against the capacity per unit area
                                broke = SHEAR
                                Fn, bx, by, bz, released, n_bonded, capacity, squeeze, n_open = flat_joint.forces(
                                    k, flat_frame, flat_bonded, nx, ny, nz, d - d0[k], Rb, knb, sig_t[k], coh[k],
                                    tanphi, mu, elastic, True)
                                e_break += released
                        if broke != 0:
                            e_break += 0.5 * tw * tw / (ksb * J)
                            tw = 0.0
                        mt[k] = tw
                    if kd != INTACT or broke != 0:
                        # the shear force above the friction cap: released at the break, rubbed off afterwards.
                        # (Each account is updated once, outside the branches, and the slip scaling is not written
                        # `sx *= ...`: numba's threaded loop otherwise takes fric for a reduction with two operators.)
                        excess = 0.0
                        if n_open == flat_joint.ELEMENTS:
                            # the grains have parted: the interface is forgotten, its shear force with it
                            flat_bonded[k, 0] = -1
                            excess = 0.5 * smag * smag / (ksb * A)
                            sx = 0.0; sy = 0.0; sz = 0.0
                            Fn = 0.0; bx = 0.0; by = 0.0; bz = 0.0
                        else:
                            slip_cap = mu * squeeze
                            if smag > slip_cap:
                                if broke != 0:
                                    excess = 0.5 * (smag * smag - slip_cap * slip_cap) / (ksb * A)
                                else:
                                    excess = (smag - slip_cap) * slip_cap / (ksb * A)
                                slip_scale = slip_cap / smag
                                sx = sx * slip_scale; sy = sy * slip_scale; sz = sz * slip_scale
                        released_shear = excess if broke != 0 else 0.0
                        rubbed = excess - released_shear
                        e_break += released_shear
                        fric += rubbed
                    fnx = Fn * nx; fny = Fn * ny; fnz = Fn * nz
                    mx = bx + tw * nx; my = by + tw * ny; mz = bz + tw * nz
                    if damping_ratio > 0.0 and (kd == INTACT or Fn < 0.0):
                        fd, pw = dashpot(damping_ratio, knb * A, mass[i], mass[j], rvn, -1.0 if kd == INTACT else -Fn)
                        fnx += fd * nx; fny += fd * ny; fnz += fd * nz
                        e_visc += pw * dt
                elif kd == INTACT and law == LAW_JCFPM:
                    kn = 2.0 * Ec * ri * rj / L
                    ks = kn / kratio
                    A = np.pi * rmin * rmin
                    Fc = kn * (d0[k] - d)                   # compression positive
                    sx += ks * tx; sy += ks * ty; sz += ks * tz
                    if not elastic and -Fc > sig_t[k] * A:
                        broke = TENSILE
                        e_break += 0.5 * Fc * Fc / kn + 0.5 * (sx * sx + sy * sy + sz * sz) / ks
                        sx = 0.0; sy = 0.0; sz = 0.0
                    else:
                        smax = coh[k] * A + Fc * tanphi
                        smag = np.sqrt(sx * sx + sy * sy + sz * sz)
                        if not elastic and smag > smax:
                            broke = SHEAR
                            e_break += 0.5 * Fc * Fc / kn + 0.5 * smag * smag / ks
                            sx = 0.0; sy = 0.0; sz = 0.0
                        else:
                            fnx = -Fc * nx; fny = -Fc * ny; fnz = -Fc * nz
                            li = ri - 0.5 * (L - d); lj = rj - 0.5 * (L - d)
                if broke != 0:
                    # the contact that takes over keeps part of the bond's energy: only the rest is released
                    # (a flat joint's interface keeps its own and has released the rest)
                    if d < Lc and not flat:
                        if law == LAW_JCFPM:
                            kc = 2.0 * Ec * ri * rj / L
                        else:
                            kc = np.pi * rmin * rmin * Ec / L
                        e_break += -0.5 * kc * (Lc - d) ** 2  # += : numba's prange takes one reduction operator
                    kind[k] = BROKEN
                    kd = BROKEN
                    broken_step[k] = step
                    crack_type[k] = broke
                    crack_pos[k, 0] = pos[i, 0] + (ri + 0.5 * (d - L)) * nx
                    crack_pos[k, 1] = pos[i, 1] + (ri + 0.5 * (d - L)) * ny
                    crack_pos[k, 2] = pos[i, 2] + (ri + 0.5 * (d - L)) * nz
                    if broke == TENSILE:
                        n_t += 1
                    else:
                        n_s += 1
                if kd != INTACT and not flat:
                    if d < Lc:
                        ov = Lc - d
                        if law == LAW_JCFPM:
                            kn = 2.0 * Ec * ri * rj / L
                            li = ri - 0.5 * ov; lj = rj - 0.5 * ov
                        else:
                            kn = np.pi * rmin * rmin * Ec / L
                            li = ri - 0.5 * ov; lj = rj - 0.5 * ov
                        ks = kn / kratio
                        sx += ks * tx; sy += ks * ty; sz += ks * tz
                        Fc = kn * ov
                        fmax = mu * Fc
                        joint = crack_type[k] == JOINT
                        if joint:
                            fmax = muj * Fc + coh[k]
                        smag = np.sqrt(sx * sx + sy * sy + sz * sz)
                        if smag > fmax:
                            # Coulomb slip: energy dissipated = slip distance * friction force
                            fric += (smag - fmax) * fmax / ks
                            if joint and coh[k] > 0.0:
                                # the joint contact's cohesion fails: its share of the shear force is released
                                f2 = muj * Fc
                                e_break += 0.5 * (fmax * fmax - f2 * f2) / ks
                                coh[k] = 0.0
                                fmax = f2
                            sc = fmax / smag
                            sx *= sc; sy *= sc; sz *= sc
                        fnx = -Fc * nx; fny = -Fc * ny; fnz = -Fc * nz
                        if damping_ratio > 0.0 and law != LAW_JCFPM:
                            fd, pw = dashpot(damping_ratio, kn, mass[i], mass[j], rvn, Fc)
                            fnx += fd * nx; fny += fd * ny; fnz += fd * nz
                            e_visc += pw * dt
                        if mu_r > 0.0 and law != LAW_JCFPM and not joint:
                            kr, rr = rolling_stiffness(kn, ri, rj, mu_r)
                            mx, my, mz, lost = rolling_moment(
                                mb[k, 0], mb[k, 1], mb[k, 2], ax, ay, az, nx, ny, nz,
                                (angvel[j, 0] - angvel[i, 0]) * dt, (angvel[j, 1] - angvel[i, 1]) * dt,
                                (angvel[j, 2] - angvel[i, 2]) * dt, kr, mu_r * rr * Fc)
                            mb[k, 0] = mx; mb[k, 1] = my; mb[k, 2] = mz
                            fric += lost
                    else:
                        sx = 0.0; sy = 0.0; sz = 0.0
                        if mu_r > 0.0:
                            mb[k, 0] = 0.0; mb[k, 1] = 0.0; mb[k, 2] = 0.0
                fs[k, 0] = sx; fs[k, 1] = sy; fs[k, 2] = sz
                fx = fnx + keep * sx; fy = fny + keep * sy; fz = fnz + keep * sz
                # torque of the force about each centre: contact point at +li n from i, -lj n from j
                q0, q1, q2 = _cross(nx, ny, nz, fx, fy, fz)
                fbuf[t, i, 0] += fx; fbuf[t, i, 1] += fy; fbuf[t, i, 2] += fz
                fbuf[t, i, 3] += li * q0 + mx; fbuf[t, i, 4] += li * q1 + my; fbuf[t, i, 5] += li * q2 + mz
                fbuf[t, j, 0] -= fx; fbuf[t, j, 1] -= fy; fbuf[t, j, 2] -= fz
                fbuf[t, j, 3] += lj * q0 - mx; fbuf[t, j, 4] += lj * q1 - my; fbuf[t, j, 5] += lj * q2 - mz
    return n_t, n_s, fric, e_break, e_visc


@njit(cache=True)
def interaction_energy(pos, rad, inter, par):
    """Elastic energy stored in bonds and contacts (smooth joints: closure along the joint normal; a softening
    bond stores (1 - D) of its undamaged energy, all of a compressive normal force's)."""
    (ii, jj, kind, d0, nprev, fs, mb, mt, sig_t, coh, broken_step, crack_type, crack_pos, damage, flat_frame,
     flat_bonded) = inter
    law = int(par[LAW])
    Ec = par[EC]; kratio = par[KRATIO]; Eb = par[EB]; lam = par[LAMBDA]
    e = 0.0
    for k in prange(len(ii)):
        i = ii[k]; j = jj[k]
        ri = rad[i]; rj = rad[j]
        L = ri + rj
        d = np.sqrt((pos[j, 0] - pos[i, 0]) ** 2 + (pos[j, 1] - pos[i, 1]) ** 2 + (pos[j, 2] - pos[i, 2]) ** 2)
        s2 = fs[k, 0] ** 2 + fs[k, 1] ** 2 + fs[k, 2] ** 2
        rmin = min(ri, rj)
        flat = law == LAW_FLAT_JOINT and k < len(flat_frame) and flat_bonded[k, 0] >= 0
        if flat and (kind[k] == INTACT or crack_type[k] != JOINT):
            Rb = lam * rmin
            A = np.pi * Rb * Rb
            knb = Eb / L
            ksb = knb / kratio
            e += (flat_joint.stored_energy(k, flat_frame, flat_bonded, d - d0[k], Rb, knb)
                  + 0.5 * s2 / (ksb * A) + 0.5 * mt[k] ** 2 / (ksb * 0.5 * np.pi * Rb ** 4))
        elif kind[k] == INTACT:
            if law == LAW_PARALLEL_BOND:
                Rb = lam * rmin
                A = np.pi * Rb * Rb
                I = 0.25 * np.pi * Rb ** 4
                knb = Eb / L
                ksb = knb / kratio
                Fn = knb * A * (d - d0[k])
                wn = 0.5 * Fn * Fn / (knb * A)
                wt = 0.5 * s2 / (ksb * A) + 0.5 * (mb[k, 0] ** 2 + mb[k, 1] ** 2 + mb[k, 2] ** 2) / (knb * I) \
                    + 0.5 * mt[k] ** 2 / (ksb * 2.0 * I)
                if damage[k] > 0.0:
                    if Fn > 0.0:
                        wt += wn
                        wn = 0.0
                    wt *= 1.0 - damage[k]
                e += wn + wt
            else:
                kn = 2.0 * Ec * ri * rj / L
                e += 0.5 * kn * (d0[k] - d) ** 2 + 0.5 * s2 / (kn / kratio)
        elif crack_type[k] == JOINT:
            dx = pos[j, 0] - pos[i, 0]; dy = pos[j, 1] - pos[i, 1]; dz = pos[j, 2] - pos[i, 2]
            gn = abs(dx * par[NJX] + dy * par[NJY] + dz * par[NJZ])
            ovj = crack_pos[k, 0] - gn
            lat2 = dx * dx + dy * dy + dz * dz - gn * gn
            if ovj > 0.0 and lat2 < L * L:
                kn = np.pi * rmin * rmin * Ec / L
                e += 0.5 * kn * ovj * ovj + 0.5 * s2 / (kn / kratio)
        else:
            Lc = L
            if d0[k] > 0.0 and d0[k] < L:
                Lc = d0[k]
            if d < Lc:
                kn = 2.0 * Ec * ri * rj / L if law == LAW_JCFPM else np.pi * rmin * rmin * Ec / L
                e += 0.5 * kn * (Lc - d) ** 2 + 0.5 * s2 / (kn / kratio)
                if par[MU_R] > 0.0 and law != LAW_JCFPM:
                    kr, _ = rolling_stiffness(kn, ri, rj, par[MU_R])
                    e += rolling_energy(mb[k, 0], mb[k, 1], mb[k, 2], kr)
    return e


# one source, two compilations: serial (best on a loaded machine) and threaded (see twins.py)
interaction_forces_serial, interaction_forces_parallel = serial_and_parallel(interaction_forces, error_model="numpy")
