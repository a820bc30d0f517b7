"""Rigid walls (numba): infinite planes (platens, supports) and the conical pick with a spherical
tip (docs/physics.md, "The pick"), optionally truncated by a worn flat (mechanisms/wear.py). Serial loop over particles: the wall reactions are sums, and the
loop is cheap next to the bond kernel.

Wall contact springs: kn_w = pi r^2 E_c / r (a sphere against a rigid wall is the half of a pair of
equal spheres, so twice the pair stiffness), ks_w = kn_w / (kn/ks).
"""
import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def cone_distance(x, y, z, c, a, sin_al, cos_al, rt):
    """Signed distance from a point to the pick surface and the outward unit normal there."""
    wx = x - c[0]; wy = y - c[1]; wz = z - c[2]
    s = wx * a[0] + wy * a[1] + wz * a[2]
    px = wx - s * a[0]; py = wy - s * a[1]; pz = wz - s * a[2]
    rho = np.sqrt(px * px + py * py + pz * pz)
    if s * cos_al + rho * sin_al < 0.0:
        dw = np.sqrt(s * s + rho * rho)
        if dw < 1e-300:
            return -rt, -a[0], -a[1], -a[2]
        return dw - rt, wx / dw, wy / dw, wz / dw
    if rho < 1e-300:
        # on the axis above the tip centre: any radial direction works
        ex = 1.0; ey = 0.0; ez = 0.0
        if abs(a[0]) > 0.9:
            ex = 0.0; ey = 1.0
        p = ex * a[0] + ey * a[1] + ez * a[2]
        ex -= p * a[0]; ey -= p * a[1]; ez -= p * a[2]
        nn = np.sqrt(ex * ex + ey * ey + ez * ez)
        ex /= nn; ey /= nn; ez /= nn
    else:
        ex = px / rho; ey = py / rho; ez = pz / rho
    d = rho * cos_al - s * sin_al - rt
    return d, cos_al * ex - sin_al * a[0], cos_al * ey - sin_al * a[1], cos_al * ez - sin_al * a[2]


@njit(cache=True, error_model="numpy")
def pick_distance(x, y, z, c, a, geom):
    """Signed distance and outward normal of the pick with the packed geometry `geom` = [sin alpha,
    cos alpha, r_t, friction, s_f, rho_f]: the sphere-capped cone, truncated by a worn flat of radius
    rho_f normal to the axis at s_f (axial position from the sphere centre; mechanisms/wear.py) when
    rho_f > 0. The body is convex: below the flat plane and within rho_f the flat is nearest; below it
    and outside rho_f the side surface if its nearest point is above the flat, else the flat's rim."""
    d, nx, ny, nz = cone_distance(x, y, z, c, a, geom[0], geom[1], geom[2])
    rho_f = geom[5]
    if rho_f <= 0.0:
        return d, nx, ny, nz
    s_f = geom[4]
    wx = x - c[0]; wy = y - c[1]; wz = z - c[2]
    s = wx * a[0] + wy * a[1] + wz * a[2]
    d_flat = s_f - s
    if d_flat <= 0.0:
        if d <= 0.0 and d_flat > d:
            return d_flat, -a[0], -a[1], -a[2]
        return d, nx, ny, nz
    px = wx - s * a[0]; py = wy - s * a[1]; pz = wz - s * a[2]
    rho = np.sqrt(px * px + py * py + pz * pz)
    if rho <= rho_f:
        return d_flat, -a[0], -a[1], -a[2]
    if s - d * (nx * a[0] + ny * a[1] + nz * a[2]) >= s_f:
        return d, nx, ny, nz
    # the rim of the flat: E = c + s_f a + rho_f e_rho
    ex = wx - s_f * a[0] - rho_f * px / rho
    ey = wy - s_f * a[1] - rho_f * py / rho
    ez = wz - s_f * a[2] - rho_f * pz / rho
    de = np.sqrt(ex * ex + ey * ey + ez * ez)
    return de, ex / de, ey / de, ez / de


@njit(cache=True, error_model="numpy")
def wall_forces(pos, vel, angvel, rad, fbuf, plane_pt, plane_n, plane_v, plane_force,
                pick_on, pick_c, pick_a, pick_v, pick_geom, pick_fs, pick_force, Ec, kratio, dt):
    """Forces of all walls on the particles (added into fbuf[0]). Returns (power of the walls on the
    particles, pick friction dissipation). plane_force / pick_force get the force ON the particles."""
    n = len(rad)
    npl = len(plane_pt)
    power = 0.0
    fric = 0.0
    for q in range(npl):
        plane_force[q, 0] = 0.0; plane_force[q, 1] = 0.0; plane_force[q, 2] = 0.0
    pick_force[0] = 0.0; pick_force[1] = 0.0; pick_force[2] = 0.0
    if npl == 0 and not pick_on:
        return power, fric
    sin_al = pick_geom[0]; cos_al = pick_geom[1]; rt = pick_geom[2]; mu_p = pick_geom[3]
    # cheap reject: particles lower than the tip sphere bottom minus their size cannot miss it here,
    # so test only by the distance function (few flops)
    for p in range(n):
        fx = 0.0; fy = 0.0; fz = 0.0
        txq = 0.0; tyq = 0.0; tzq = 0.0
        r = rad[p]
        kn = np.pi * r * Ec
        for q in range(npl):
            dd = (pos[p, 0] - plane_pt[q, 0]) * plane_n[q, 0] + (pos[p, 1] - plane_pt[q, 1]) * plane_n[q, 1] \
                + (pos[p, 2] - plane_pt[q, 2]) * plane_n[q, 2]
            if dd < r and dd > -r:
                f = kn * (r - dd)
                gx = f * plane_n[q, 0]; gy = f * plane_n[q, 1]; gz = f * plane_n[q, 2]
                fx += gx; fy += gy; fz += gz
                plane_force[q, 0] += gx; plane_force[q, 1] += gy; plane_force[q, 2] += gz
                power += gx * plane_v[q, 0] + gy * plane_v[q, 1] + gz * plane_v[q, 2]
        if pick_on:
            d, nx, ny, nz = pick_distance(pos[p, 0], pos[p, 1], pos[p, 2], pick_c, pick_a, pick_geom)
            if d < r:
                ov = r - d
                ks = kn / kratio
                # slip of the particle's contact point relative to the pick
                wx = angvel[p, 1] * (-r * nz) - angvel[p, 2] * (-r * ny)
                wy = angvel[p, 2] * (-r * nx) - angvel[p, 0] * (-r * nz)
                wz = angvel[p, 0] * (-r * ny) - angvel[p, 1] * (-r * nx)
                rvx = vel[p, 0] + wx - pick_v[0]
                rvy = vel[p, 1] + wy - pick_v[1]
                rvz = vel[p, 2] + wz - pick_v[2]
                rn = rvx * nx + rvy * ny + rvz * nz
                sx = pick_fs[p, 0]; sy = pick_fs[p, 1]; sz = pick_fs[p, 2]
                m0 = np.sqrt(sx * sx + sy * sy + sz * sz)
                pr = sx * nx + sy * ny + sz * nz
                sx -= pr * nx; sy -= pr * ny; sz -= pr * nz
                m1 = np.sqrt(sx * sx + sy * sy + sz * sz)
                if m1 > 0.0:
                    sx *= m0 / m1; sy *= m0 / m1; sz *= m0 / m1
                sx -= ks * (rvx - rn * nx) * dt
                sy -= ks * (rvy - rn * ny) * dt
                sz -= ks * (rvz - rn * nz) * dt
                fn = kn * ov
                fmax = mu_p * fn
                sm = np.sqrt(sx * sx + sy * sy + sz * sz)
                if sm > fmax:
                    fric += (sm - fmax) * fmax / ks
                    if sm > 0.0:
                        sx *= fmax / sm; sy *= fmax / sm; sz *= fmax / sm
                pick_fs[p, 0] = sx; pick_fs[p, 1] = sy; pick_fs[p, 2] = sz
                gx = fn * nx + sx; gy = fn * ny + sy; gz = fn * nz + sz
                fx += gx; fy += gy; fz += gz
                # torque about the centre of a force applied at -r n
                txq += (-r * ny) * gz - (-r * nz) * gy
                tyq += (-r * nz) * gx - (-r * nx) * gz
                tzq += (-r * nx) * gy - (-r * ny) * gx
                pick_force[0] += gx; pick_force[1] += gy; pick_force[2] += gz
                power += gx * pick_v[0] + gy * pick_v[1] + gz * pick_v[2]
            else:
                pick_fs[p, 0] = 0.0; pick_fs[p, 1] = 0.0; pick_fs[p, 2] = 0.0
        fbuf[0, p, 0] += fx; fbuf[0, p, 1] += fy; fbuf[0, p, 2] += fz
        fbuf[0, p, 3] += txq; fbuf[0, p, 4] += tyq; fbuf[0, p, 5] += tzq
    return power, fric


@njit(cache=True, error_model="numpy")
def wall_energy(pos, rad, plane_pt, plane_n, pick_on, pick_c, pick_a, pick_geom, pick_fs, Ec, kratio):
    e = 0.0
    for p in range(len(rad)):
        r = rad[p]
        kn = np.pi * r * Ec
        for q in range(len(plane_pt)):
            dd = (pos[p, 0] - plane_pt[q, 0]) * plane_n[q, 0] + (pos[p, 1] - plane_pt[q, 1]) * plane_n[q, 1] \
                + (pos[p, 2] - plane_pt[q, 2]) * plane_n[q, 2]
            if dd < r and dd > -r:
                e += 0.5 * kn * (r - dd) ** 2
        if pick_on:
            d, nx, ny, nz = pick_distance(pos[p, 0], pos[p, 1], pos[p, 2], pick_c, pick_a, pick_geom)
            if d < r:
                e += 0.5 * kn * (r - d) ** 2 + 0.5 * (pick_fs[p, 0] ** 2 + pick_fs[p, 1] ** 2
                                                    + pick_fs[p, 2] ** 2) / (kn / kratio)
    return e
