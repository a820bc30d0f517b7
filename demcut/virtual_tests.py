"""Virtual lab tests on bonded packings: uniaxial compression (2:1 prism between platens) and the
Brazilian disc (between platens). Quasi-static: local damping 0.7 and a platen speed chosen so that
the expected peak is reached after ~`transits` elastic wave transits of the specimen.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .engine import Simulation, material_par
from .packing import PackingSpec, get_packing

# Specimen size in particle diameters per fidelity (smaller than the lab's, same shape; the usual
# practice, DESIGN.md 4). UCS: prism width; BTS: disc diameter.
SPECIMEN_DIAMETERS = {"smoke": (8, 10), "coarse": (12, 16), "paper": (16, 20)}


@dataclass
class LabResult:
    strength: float          # UCS or BTS, Pa
    young: float             # E from the UCS curve (nan for BTS), Pa
    strain: np.ndarray
    stress: np.ndarray
    n_particles: int
    steps: int
    wall_s: float
    cracks_tensile: int
    cracks_shear: int


def _bonded(mat, pos, rad, damping, elastic, seed):
    sim = Simulation(pos, rad, mat.density, material_par(mat, damping=damping, elastic=elastic))
    rng = np.random.default_rng(seed + 7919)
    sim.bond(gamma=mat.bond_range, tensile=mat.bond_tensile_strength, cohesion=mat.bond_cohesion,
             scatter=mat.strength_scatter, rng=rng)
    sim.dt = sim.critical_dt(0.25)
    return sim


def _gauges(pos):
    """Particle sets for strain gauges: axial (upper/lower quarter bands of the middle half) and
    lateral (x and y outer bands of the middle height), so platen seating does not enter E or nu."""
    z = pos[:, 2]; zq = np.quantile(z, [0.2, 0.35, 0.65, 0.8])
    lo = (z > zq[0]) & (z < zq[1]); hi = (z > zq[2]) & (z < zq[3])
    mid = (z > zq[1]) & (z < zq[2])
    g = {"lo": lo, "hi": hi}
    for c, name in ((0, "x"), (1, "y")):
        q = np.quantile(pos[mid, c], [0.15, 0.85])
        g[name + "lo"] = mid & (pos[:, c] < q[0]); g[name + "hi"] = mid & (pos[:, c] > q[1])
    return g


def _gauge_strain(pos, ref, g):
    def e(c, a, b):
        return ((pos[g[b], c].mean() - pos[g[a], c].mean()) - (ref[g[b], c].mean() - ref[g[a], c].mean())) \
            / (ref[g[b], c].mean() - ref[g[a], c].mean())
    return -e(2, "lo", "hi"), 0.5 * (e(0, "xlo", "xhi") + e(1, "ylo", "yhi"))


def _load(sim, h0, area_or_none, v, strain_guess, max_strain, chunk, bts_dims=None, gauges=None):
    """Move two z-platens together at v each until the stress drops below 70 % of its peak."""
    strains, stresses = [], []
    peak = 0.0
    ref = sim.pos.copy()
    sim.gauge_axial, sim.gauge_lateral = [], []
    while True:
        _, pf = sim.run(chunk)
        if gauges is not None:
            ea, el = _gauge_strain(sim.pos, ref, gauges)
            sim.gauge_axial.append(ea); sim.gauge_lateral.append(el)
        gap = sim.plane_pt[1, 2] - sim.plane_pt[0, 2]
        eps = (h0 - gap) / h0
        f = 0.5 * (pf[0, 2] - pf[1, 2])        # mean platen load (compression positive)
        s = f / area_or_none if area_or_none else 2.0 * f / (math.pi * bts_dims[0] * bts_dims[1])
        strains.append(eps); stresses.append(s)
        peak = max(peak, s)
        if (peak > 0 and s < 0.7 * peak and eps > 0.3 * strain_guess) or eps > max_strain \
                or sim.step > 400_000:
            break
    return np.array(strains), np.array(stresses)


def _speed(mat, h, dt, strain_guess, transits):
    c = math.sqrt(mat.contact_modulus / mat.density)          # rough bar speed of the assembly
    t_transit = h / c
    return 0.5 * strain_guess * h / (transits * t_transit)     # each platen moves half


def ucs_test(mat, resolution, fidelity="smoke", seed=0, ucs_guess=20e6, young_guess=3e9,
             damping=0.7, transits=30, elastic=False, max_strain=None, width_diameters=None):
    t0 = time.time()
    nd = width_diameters or SPECIMEN_DIAMETERS[fidelity][0]
    w = nd * resolution
    spec = PackingSpec(box=(w, w, 2 * w), mean_radius=resolution / 2, seed=seed)
    pk = get_packing(spec)
    sim = _bonded(mat, pk.pos, pk.radius, damping, elastic, seed)
    zlo = (pk.pos[:, 2] - pk.radius).min(); zhi = (pk.pos[:, 2] + pk.radius).max()
    h0 = zhi - zlo
    strain_guess = ucs_guess / young_guess
    v = _speed(mat, h0, sim.dt, strain_guess, transits)
    sim.planes([[0, 0, zlo], [0, 0, zhi]], [[0, 0, 1], [0, 0, -1]], [[0, 0, v], [0, 0, -v]])
    chunk = max(20, int(0.01 * strain_guess * h0 / (2 * v) / sim.dt))
    eps, sig = _load(sim, h0, w * w, v, strain_guess, max_strain or 4 * strain_guess, chunk,
                     gauges=_gauges(sim.pos))
    k = int(np.argmax(sig))
    peak = sig[k]
    # E and nu: least-squares slopes of the pre-peak curve between 20 % and 50 % of the peak (the
    # range labs use) against the gauge strains (interior particles, free of platen seating).
    ga = np.asarray(sim.gauge_axial); gl = np.asarray(sim.gauge_lateral)
    sel = (np.arange(len(sig)) <= k) & (sig > 0.2 * peak) & (sig < 0.5 * peak)
    if elastic:
        sel = np.arange(len(sig)) >= len(sig) // 4
    young = np.polyfit(ga[sel], sig[sel], 1)[0] if sel.sum() >= 2 else float("nan")
    poisson = np.polyfit(ga[sel], gl[sel], 1)[0] if sel.sum() >= 2 else float("nan")
    a = dict(zip(["t", "s"], sim.acc[5:7]))
    out = LabResult(float(peak), float(young), eps, sig, sim.n, sim.step, time.time() - t0,
                    int(a["t"]), int(a["s"]))
    out.poisson = float(poisson)
    return out


def brazilian_test(mat, resolution, fidelity="smoke", seed=0, bts_guess=4e6, young_guess=3e9,
                   damping=0.7, transits=30, diameter_diameters=None):
    t0 = time.time()
    nd = diameter_diameters or SPECIMEN_DIAMETERS[fidelity][1]
    D = nd * resolution
    H = 0.5 * D
    spec = PackingSpec(box=(D, H, D), mean_radius=resolution / 2, seed=seed + 1000)
    pk = get_packing(spec)
    rr = np.hypot(pk.pos[:, 0] - D / 2, pk.pos[:, 2] - D / 2)
    keep = rr + pk.radius <= D / 2 + 0.5 * pk.radius
    pos, rad = pk.pos[keep], pk.radius[keep]
    sim = _bonded(mat, pos, rad, damping, False, seed)
    zlo = (pos[:, 2] - rad).min(); zhi = (pos[:, 2] + rad).max()
    h0 = zhi - zlo
    # a disc fails at a diametral strain of order 3 BTS / E
    strain_guess = 3 * bts_guess / young_guess
    v = _speed(mat, h0, sim.dt, strain_guess, transits)
    sim.planes([[0, 0, zlo], [0, 0, zhi]], [[0, 0, 1], [0, 0, -1]], [[0, 0, v], [0, 0, -v]])
    chunk = max(20, int(0.01 * strain_guess * h0 / (2 * v) / sim.dt))
    eps, sig = _load(sim, h0, None, v, strain_guess, 6 * strain_guess, chunk, bts_dims=(D, H))
    return LabResult(float(sig.max()), float("nan"), eps, sig, sim.n, sim.step, time.time() - t0,
                     int(sim.acc[5]), int(sim.acc[6]))
