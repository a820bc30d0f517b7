"""Per-element constitutive update: elasticity, Rankine tensile damage, Drucker-Prager shear damage.

All functions are numba `inline` helpers called from the element loop in `explicit.py`; they work on
scalars and tiny local arrays, never allocate per call beyond those.

Law (the crack-band damage law of femcut/README.md, with the choices stated):
- effective stress s = lambda tr(eps) I + 2 mu eps;
- tensile equivalent strain: Rankine, <s_1>_+ / E (Mazars' positive-strain norm would start tensile damage in
  uniaxial compression at nu sqrt(2) eps, i.e. at about 0.6 UCS for these rocks, and tie UCS to ft);
- shear equivalent strain: Drucker-Prager measure of the compressive part s_- of the effective stress,
  m = (a I1(s_-) + sqrt(J2(s_-))) / (1/sqrt(3) - a) / E, which equals |s| / E in uniaxial compression, so
  the onset is the Mohr-Coulomb UCS. Using s_- (not s) leaves the tensile regime to the Rankine branch;
  with full s, the Brazilian centre (s_1 = ft, s_3 = -3 ft) would yield in shear first for every layer
  whose UCS/BTS is below about 6 (all five here);
- or, with Material.hoek_brown_m = m > 0, Hoek-Brown's measure of s_-: with sc1 >= sc3 >= 0 its largest and
  smallest compressions, the q that puts (sc1, sc3) on s1 = s3 + q sqrt(m s3 / q + 1), divided by E. It too is
  |s| / E in uniaxial compression, so fc stays the UCS; under confinement it grows as sqrt(s3), not linearly;
- or, with Material.mohr_coulomb_onset, Mohr-Coulomb's measure (sc1 - k sc3) / E, the same line as the cone's
  in triaxial compression but blind to s2;
- exponential softening with crack band: d = 1 - (e0/k) exp(-(k - e0)/(ef - e0)), ef = G/(f h) + e0/2;
- nominal stress (1 - d_t) s_+ + (1 - d_c) s_-, the split built from eigenvalues only (one projector);
  with crushed_keeps_pressure, (1 - d_t) s_+ (none once d_c reaches d_crit) + p_- I + w dev(s_-).
"""
from __future__ import annotations

import math

from numba import njit

from .material import (P_CRACK_D, P_CRUSH_P, P_DCRIT, P_DP_A, P_E, P_ELASTIC, P_ERODE_T, P_FC, P_FT, P_GC, P_GF,
                       P_HB_M, P_LAMBDA, P_MC_K, P_MU)

SQRT3 = math.sqrt(3.0)


@njit(inline="always", cache=True)
def sym_eigvals(a00, a11, a22, a01, a02, a12):
    """Eigenvalues s1 >= s2 >= s3 of a symmetric 3x3 (trigonometric closed form)."""
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1
    if p2 <= 1e-300:
        return q, q, q
    p = math.sqrt(p2 / 6.0)
    r = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02)) / (
        2.0 * p * p * p)
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    c = math.cos(phi)
    sn = math.sqrt(max(0.0, 1.0 - c * c))  # phi in [0, pi/3]: sin >= 0
    s1 = q + 2.0 * p * c
    s3 = q + p * (-c - SQRT3 * sn)  # 2 cos(phi + 2 pi / 3) = -cos(phi) - sqrt(3) sin(phi)
    return s1, 3.0 * q - s1 - s3, s3


@njit(inline="always", cache=True)
def hoek_brown_stress(sc1, sc3, m):
    """The uniaxial strength q whose Hoek-Brown envelope s1 = s3 + q sqrt(m s3 / q + 1) passes through the
    compressions sc1 >= sc3 >= 0: the root of q^2 + m sc3 q - (sc1 - sc3)^2 = 0. It is homogeneous of degree 1
    and at most sc1 - sc3, so |s| and sqrt(2) |dev s| bound it."""
    d = sc1 - sc3
    b = m * sc3
    return 2.0 * d * d / (b + math.sqrt(b * b + 4.0 * d * d)) if d > 0.0 else 0.0


@njit(inline="always", cache=True)
def softening(kappa, e0, ef):
    """Exponential softening damage for history kappa >= e0."""
    if kappa <= e0:
        return 0.0
    return 1.0 - (e0 / kappa) * math.exp(-(kappa - e0) / (ef - e0))


@njit(inline="always", cache=True)
def band_failure_strain(g, f, h, e0):
    """ef = G / (f h) + e0 / 2, kept above e0 (an element beyond the crack-band limit would snap back)."""
    ef = g / (f * h) + 0.5 * e0
    return max(ef, 1.05 * e0)


@njit(inline="always", cache=True)
def projector_times(s, lam_a, lam_b):
    """(S - lam_a I)(S - lam_b I) for S symmetric given as (s00,s11,s22,s01,s02,s12); returns 6 comps."""
    s00, s11, s22, s01, s02, s12 = s
    a00, a11, a22 = s00 - lam_a, s11 - lam_a, s22 - lam_a
    b00, b11, b22 = s00 - lam_b, s11 - lam_b, s22 - lam_b
    return (a00 * b00 + s01 * s01 + s02 * s02,
            s01 * s01 + a11 * b11 + s12 * s12,
            s02 * s02 + s12 * s12 + a22 * b22,
            a00 * s01 + s01 * b11 + s02 * s12,
            a00 * s02 + s01 * s12 + s02 * b22,
            s01 * s02 + a11 * s12 + s12 * b22)


@njit(inline="always", cache=True)
def residual_deviator_weight(dc, a, i1, j2):
    """Share of the compressive deviator a crushed element keeps: (1 - d_c), or more if friction allows.

    Shear damage takes the cohesion, not the friction: the deviator may keep up to the Drucker-Prager cone
    without cohesion, sqrt(J2) <= a |I1| (a of the intact rock's friction angle)."""
    if j2 <= 0.0:
        return 1.0
    return max(1.0 - dc, min(1.0, a * abs(i1) / math.sqrt(j2)))


@njit(inline="always", cache=True)
def crushed_stress(s00, s11, s22, s01, s02, s12, wt, dc, a, have_eig, l1, l2, l3, p, dev2):
    """wt s_+ + pm I + w dev(s_-), pm the mean of s_-: crushed rock keeps its pressure and frictional shear.

    p and dev2 are the mean stress and |dev s|^2 of s; l1 >= l2 >= l3 its eigenvalues if have_eig."""
    r = math.sqrt(2.0 / 3.0 * dev2)
    if p - r >= 0.0:     # all eigenvalues >= 0: no compression, crushed rock carries no tension
        return (wt * s00, wt * s11, wt * s22, wt * s01, wt * s02, wt * s12)
    if not (p + r <= 0.0):
        if not have_eig:
            l1, l2, l3 = sym_eigvals(s00, s11, s22, s01, s02, s12)
        if l3 >= 0.0:
            return (wt * s00, wt * s11, wt * s22, wt * s01, wt * s02, wt * s12)
    if p + r <= 0.0 or l1 <= 0.0:     # all <= 0: s_- = s
        w = residual_deviator_weight(dc, a, 3.0 * p, 0.5 * dev2)
        return (p + w * (s00 - p), p + w * (s11 - p), p + w * (s22 - p), w * s01, w * s02, w * s12)
    s = (s00, s11, s22, s01, s02, s12)
    # mixed signs: s_+ from one projector, as in update_stress; s_- = s - s_+
    if l2 <= 0.0:
        q = projector_times(s, l2, l3)
        f = l1 / ((l1 - l2) * (l1 - l3))          # s_+ = f q
        pos = (f * q[0], f * q[1], f * q[2], f * q[3], f * q[4], f * q[5])
        pm = (l2 + l3) / 3.0
    else:
        q = projector_times(s, l1, l2)
        f = l3 / ((l3 - l1) * (l3 - l2))          # s_- = f q
        pos = (s00 - f * q[0], s11 - f * q[1], s22 - f * q[2], s01 - f * q[3], s02 - f * q[4], s12 - f * q[5])
        pm = l3 / 3.0
    m00, m11, m22 = s00 - pos[0] - pm, s11 - pos[1] - pm, s22 - pos[2] - pm     # dev(s_-)
    m01, m02, m12 = s01 - pos[3], s02 - pos[4], s12 - pos[5]
    j2 = 0.5 * (m00 * m00 + m11 * m11 + m22 * m22) + m01 * m01 + m02 * m02 + m12 * m12
    w = residual_deviator_weight(dc, a, 3.0 * pm, j2)
    return (wt * pos[0] + pm + w * m00, wt * pos[1] + pm + w * m11, wt * pos[2] + pm + w * m22,
            wt * pos[3] + w * m01, wt * pos[4] + w * m02, wt * pos[5] + w * m12)


@njit(inline="always", cache=True)
def update_stress(e, eps, prm, eprop, kt, kc, dt, dc, crack):
    """Damage update of element e for strain eps (6 comps, tensor shear), returns nominal stress (6).

    eprop (Ne, 2): each element's crack band h and strength factor (heterogeneity.py; 1 for uniform rock).
    Mutates kt, kc, dt, dc, crack at index e. Returns (stress tuple, eroded flag, cause):
    cause 1 tensile damage, 2 shear damage, 3 strain limit / inversion (set by the caller).
    """
    lam, mu, young = prm[P_LAMBDA], prm[P_MU], prm[P_E]
    e00, e11, e22, e01, e02, e12 = eps
    tr = e00 + e11 + e22
    s00 = lam * tr + 2.0 * mu * e00
    s11 = lam * tr + 2.0 * mu * e11
    s22 = lam * tr + 2.0 * mu * e22
    s01, s02, s12 = 2.0 * mu * e01, 2.0 * mu * e02, 2.0 * mu * e12
    if prm[P_ELASTIC] != 0.0:
        return (s00, s11, s22, s01, s02, s12), 0
    a = prm[P_DP_A]
    hb_m, mc_k = prm[P_HB_M], prm[P_MC_K]
    # Cheap bounds: s_1 <= p + sqrt(2/3) |dev s|, m(s_-) <= |s| / (1 - sqrt(3) a) (Drucker-Prager) or
    # min(|s|, sqrt(2) |dev s|) (Hoek-Brown, Mohr-Coulomb: both at most sc1 - sc3). Below both histories
    # nothing can grow, and the eigenvalues are needed only if the two damages differ (stress split).
    p = tr * (lam + 2.0 * mu / 3.0)
    d00, d11, d22 = s00 - p, s11 - p, s22 - p
    dev2 = d00 * d00 + d11 * d11 + d22 * d22 + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12)
    norm2 = s00 * s00 + s11 * s11 + s22 * s22 + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12)
    t_bound = (p + math.sqrt(2.0 / 3.0 * dev2)) / young
    if hb_m > 0.0 or mc_k > 0.0:
        c_bound = math.sqrt(min(norm2, 2.0 * dev2)) / young
    else:
        c_bound = math.sqrt(norm2) / (1.0 - SQRT3 * a) / young
    need_t = t_bound > kt[e]
    need_c = c_bound > kc[e]
    have_eig = False
    l1 = l2 = l3 = 0.0
    if need_t or need_c:
        l1, l2, l3 = sym_eigvals(s00, s11, s22, s01, s02, s12)
        have_eig = True
        h = eprop[e, 0]
        if need_t:
            eq = max(l1, 0.0) / young
            if eq > kt[e]:
                kt[e] = eq
                ft = prm[P_FT] * eprop[e, 1]
                e0 = ft / young
                dt[e] = max(dt[e], softening(eq, e0, band_failure_strain(prm[P_GF], ft, h, e0)))
        if need_c:
            n1, n2, n3 = min(l1, 0.0), min(l2, 0.0), min(l3, 0.0)
            if hb_m > 0.0:
                eq = hoek_brown_stress(-n3, -n1, hb_m) / young
            elif mc_k > 0.0:
                eq = (mc_k * n1 - n3) / young      # sc1 - k sc3 with sc1 = -n3, sc3 = -n1
            else:
                i1 = n1 + n2 + n3
                j2 = ((n1 - n2) ** 2 + (n2 - n3) ** 2 + (n3 - n1) ** 2) / 6.0
                eq = (a * i1 + math.sqrt(j2)) / (1.0 / SQRT3 - a) / young
            if eq > kc[e]:
                kc[e] = eq
                fc = prm[P_FC] * eprop[e, 1]
                e0 = fc / young
                dc[e] = max(dc[e], softening(eq, e0, band_failure_strain(prm[P_GC], fc, h, e0)))
    cd = prm[P_CRACK_D]
    if dt[e] >= cd and (crack[e] & 1) == 0:
        crack[e] |= 1
    if dc[e] >= cd and (crack[e] & 2) == 0:
        crack[e] |= 2
    cause = 0
    dcrit = prm[P_DCRIT]
    crushed_pressure = prm[P_CRUSH_P] != 0.0
    if dc[e] >= dcrit and not crushed_pressure:
        cause = 2
    elif dt[e] >= dcrit and prm[P_ERODE_T] != 0.0:
        cause = 1
    if crushed_pressure and dc[e] > 0.0:
        # Tension is kept as the default law keeps it, (1 - d_t) s_+, until the element is crushed (d_c at
        # d_crit, where the default law erodes it); crushed rock then carries none. Scaling s_+ by
        # 1 - max(d_t, d_c) instead took the tension of the Brazilian disc's elements under the platens as their
        # shear damage grew: the disc split early, and layer b's coarse BTS could not be fitted (-19.7 % after six
        # trials, with the fit's tensile strength driven to 17 MPa).
        wt = 1.0 - dt[e] if dc[e] < dcrit else 0.0
        return crushed_stress(s00, s11, s22, s01, s02, s12, wt, dc[e], a, have_eig, l1, l2, l3, p, dev2), cause
    wt, wc = 1.0 - dt[e], 1.0 - dc[e]
    if wt == wc:
        return (wt * s00, wt * s11, wt * s22, wt * s01, wt * s02, wt * s12), cause
    if not have_eig:
        # The eigenvalues lie in p -+ sqrt(2/3) |dev s|: if that interval does not straddle 0 the split is
        # trivial and no eigenvalue is needed (a crushed element under the pick is all-compressive).
        r = math.sqrt(2.0 / 3.0 * dev2)
        if p - r >= 0.0:
            return (wt * s00, wt * s11, wt * s22, wt * s01, wt * s02, wt * s12), cause
        if p + r <= 0.0:
            return (wc * s00, wc * s11, wc * s22, wc * s01, wc * s02, wc * s12), cause
        l1, l2, l3 = sym_eigvals(s00, s11, s22, s01, s02, s12)
    s = (s00, s11, s22, s01, s02, s12)
    if l3 >= 0.0:
        return (wt * s00, wt * s11, wt * s22, wt * s01, wt * s02, wt * s12), cause
    if l1 <= 0.0:
        return (wc * s00, wc * s11, wc * s22, wc * s01, wc * s02, wc * s12), cause
    if l2 <= 0.0:
        # one positive eigenvalue: s_+ = l1 P1, P1 = (S - l2)(S - l3) / ((l1 - l2)(l1 - l3))
        q = projector_times(s, l2, l3)
        f = l1 / ((l1 - l2) * (l1 - l3)) * (wt - wc)  # s = wc s_eff + (wt - wc) s_+
        return (wc * s00 + f * q[0], wc * s11 + f * q[1], wc * s22 + f * q[2],
                wc * s01 + f * q[3], wc * s02 + f * q[4], wc * s12 + f * q[5]), cause
    # one negative eigenvalue: s_- = l3 P3, P3 = (S - l1)(S - l2) / ((l3 - l1)(l3 - l2))
    q = projector_times(s, l1, l2)
    f = l3 / ((l3 - l1) * (l3 - l2)) * (wc - wt)  # s = wt s_eff + (wc - wt) s_-
    return (wt * s00 + f * q[0], wt * s11 + f * q[1], wt * s22 + f * q[2],
            wt * s01 + f * q[3], wt * s02 + f * q[4], wt * s12 + f * q[5]), cause


@njit(inline="always", cache=True)
def strain_limit_exceeded(eps, limit):
    e00, e11, e22, e01, e02, e12 = eps
    n2 = e00 * e00 + e11 * e11 + e22 * e22 + 2.0 * (e01 * e01 + e02 * e02 + e12 * e12)
    if n2 <= limit * limit:
        return False
    l1, _, _ = sym_eigvals(e00, e11, e22, e01, e02, e12)
    return l1 > limit
