"""Virtual lab tests on bonded packings: uniaxial compression (2:1 prism between platens), the
triaxial test (the same prism with a confining pressure on its four lateral faces and, while it is
applied, on the platens; then axial loading) and the Brazilian disc (between platens). Quasi-static:
local damping 0.7 and a platen speed chosen so that the expected peak is reached after ~`transits`
elastic wave transits of the specimen. `virtual_test` is the contract's entry point
(docs/mechanisms.md); the mechanisms act as in the cutting runs (strengths, joints in the specimen
frame, confinement = the triaxial's lateral pressure).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .engine import Simulation, material_par
from .packing import PackingSpec, get_packing
from .mechanisms import softening
from .mechanisms.confinement import Confinement

# Specimen size in particle diameters per fidelity (smaller than the lab's, same shape; the usual
# practice). UCS: prism width; BTS: disc diameter.
SPECIMEN_DIAMETERS = {"smoke": (8, 10), "coarse": (12, 16), "paper": (16, 20)}


@dataclass
class LabResult:
    """One virtual lab test (docs/mechanisms.md): `peak` (Pa, the largest axial stress sigma1; for the
    Brazilian test Eq. 2's tensile strength), `young` (Pa; nan for bts), `confining_stress` (Pa), the
    recorded `strain` and `stress` (axial; from the start of the axial loading), `info` (dict: particle
    count, steps, wall time, crack counts, Poisson's ratio, ...)."""
    peak: float
    young: float
    confining_stress: float
    strain: np.ndarray
    stress: np.ndarray
    info: dict = field(default_factory=dict)

    # names the calibration and older tests read
    @property
    def strength(self):
        return self.peak

    @property
    def poisson(self):
        return self.info.get("poisson", float("nan"))

    @property
    def n_particles(self):
        return self.info["n_particles"]

    @property
    def steps(self):
        return self.info["steps"]

    @property
    def wall_s(self):
        return self.info["wall_s"]

    @property
    def cracks_tensile(self):
        return self.info["cracks_tensile"]

    @property
    def cracks_shear(self):
        return self.info["cracks_shear"]


def _info(sim, t0, **extra):
    d = {"n_particles": int(sim.n), "steps": int(sim.step), "wall_s": time.time() - t0,
         "cracks_tensile": int(sim.acc[5]), "cracks_shear": int(sim.acc[6])}
    d.update(extra)
    return d


def _bonded(mat, pos, rad, damping, elastic, seed, joints=None, porosity=0.4):
    sim = Simulation(pos, rad, mat.density, material_par(mat, damping=damping, elastic=elastic))
    rng = np.random.default_rng(seed + 7919)
    sim.bond(gamma=mat.bond_range, tensile=mat.bond_tensile_strength, cohesion=mat.bond_cohesion,
             scatter=mat.strength_scatter, rng=rng, slit_fraction=mat.slit_fraction)
    softening.apply(sim, mat.fracture_energy, porosity)
    if joints is not None:
        joints.apply(sim, porosity=porosity)
        sim.rebuild()
    sim.dt = sim.critical_dt()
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


# A test whose stress is still rising at its strain budget goes on loading, up to this many budgets: the budget
# comes from a guess (in a calibration, the target), and a specimen stronger than the guess fails past it. Ended
# there, the largest stress would be a lower bound read as the strength (aD's start material: BTS 20 MPa at the
# budget, 64 MPa at its real peak).
BUDGET_EXTENSION = 10.0
# the peak counts as passed once the stress has not exceeded it over the last fifth of the strain
PEAK_BEHIND = 0.8


def _load(sim, h0, area_or_none, v, strain_guess, max_strain, chunk, bts_dims=None, gauges=None,
          before_chunk=None, offset=0.0, progress=None, t0=None, hard_strain_limit=False):
    """Move two z-platens together at v each until the stress (less `offset`, the confining stress)
    drops below 70 % of its peak, or the strain passes `max_strain` with the peak behind it (or at once
    with `hard_strain_limit`, for elastic tests). Returns (strains, stresses, ended_by) with ended_by
    "failure", "strain_budget" (the peak passed, no 30 % drop), "strain_limit" or "step_limit" (still
    rising: the largest stress is a lower bound of the strength)."""
    strains, stresses = [], []
    peak = 0.0
    eps_peak = 0.0
    ref = sim.pos.copy()
    sim.gauge_axial, sim.gauge_lateral = [], []
    while True:
        if before_chunk is not None:
            before_chunk()
        _, pf = sim.run(chunk)
        if gauges is not None:
            ea, el = _gauge_strain(sim.pos, ref, gauges)
            sim.gauge_axial.append(ea); sim.gauge_lateral.append(el)
        gap = sim.plane_pt[1, 2] - sim.plane_pt[0, 2]
        eps = (h0 - gap) / h0
        f = 0.5 * (pf[0, 2] - pf[1, 2])        # mean platen load (compression positive)
        s = f / area_or_none if area_or_none else 2.0 * f / (math.pi * bts_dims[0] * bts_dims[1])
        strains.append(eps); stresses.append(s)
        if s - offset > peak:
            peak, eps_peak = s - offset, eps
        if progress is not None:
            progress(sim.step, 0, eps, s, time.time() - (t0 or 0.0))
        ended_by = None
        if peak > 0 and s - offset < 0.7 * peak and eps > 0.3 * strain_guess:
            ended_by = "failure"
        elif eps > max_strain and not hard_strain_limit and eps_peak < PEAK_BEHIND * eps:
            ended_by = "strain_budget"
        elif eps > (1.0 if hard_strain_limit else BUDGET_EXTENSION) * max_strain:
            ended_by = "strain_limit"
        elif sim.step > 400_000:
            ended_by = "step_limit"
        if ended_by:
            return np.array(strains), np.array(stresses), ended_by


def _speed(mat, h, dt, strain_guess, transits):
    c = math.sqrt(mat.contact_modulus / mat.density)          # rough bar speed of the assembly
    t_transit = h / c
    return 0.5 * strain_guess * h / (transits * t_transit)     # each platen moves half


def ucs_test(mat, resolution, fidelity="smoke", seed=0, ucs_guess=20e6, young_guess=3e9,
             damping=0.7, transits=30, elastic=False, max_strain=None, width_diameters=None,
             confining_stress=0.0, joints=None, progress=None):
    """Uniaxial compression of a 2:1 prism (load along z); with confining_stress > 0 the triaxial
    test: the lateral faces carry the pressure (mechanisms/confinement.py, boundary-particle
    pressure) and, while it is ramped up and equilibrated, the platens are servo-controlled to the
    same stress; then the platens close at constant speed with the lateral pressure held."""
    t0 = time.time()
    nd = width_diameters or SPECIMEN_DIAMETERS[fidelity][0]
    w = nd * resolution
    spec = PackingSpec(box=(w, w, 2 * w), mean_radius=resolution / 2, seed=seed)
    pk = get_packing(spec)
    sim = _bonded(mat, pk.pos, pk.radius, damping, elastic, seed, joints=joints, porosity=pk.porosity)
    zlo = (pk.pos[:, 2] - pk.radius).min(); zhi = (pk.pos[:, 2] + pk.radius).max()
    h0 = zhi - zlo
    strain_guess = ucs_guess / young_guess
    v = _speed(mat, h0, sim.dt, strain_guess, transits)
    chunk = max(20, int(0.01 * strain_guess * h0 / (2 * v) / sim.dt))
    before = None
    hydro_steps = 0
    if confining_stress > 0.0:
        sim.planes([[0, 0, zlo], [0, 0, zhi]], [[0, 0, 1], [0, 0, -1]], [[0, 0, 0.0], [0, 0, 0.0]])
        hydro_steps = _hydrostatic(sim, confining_stress, w * w, young_guess, chunk)
        conf = Confinement(confining_stress)
        everyone = np.ones(sim.n, bool)

        def before():
            conf.update(sim, everyone)
        h0 = sim.plane_pt[1, 2] - sim.plane_pt[0, 2]
        strain_guess = (ucs_guess + 3.0 * confining_stress) / young_guess
    sim.planes(sim.plane_pt if confining_stress > 0.0 else [[0, 0, zlo], [0, 0, zhi]], [[0, 0, 1], [0, 0, -1]],
               [[0, 0, v], [0, 0, -v]])
    eps, sig, ended_by = _load(sim, h0, w * w, v, strain_guess, max_strain or 4 * strain_guess, chunk,
                               gauges=_gauges(sim.pos), before_chunk=before, offset=confining_stress,
                               progress=progress, t0=t0, hard_strain_limit=elastic or max_strain is not None)
    k = int(np.argmax(sig))
    peak = sig[k]
    # E and nu: least-squares slopes of the pre-peak curve between 20 % and 50 % of the peak (the
    # range labs use) against the gauge strains (interior particles, free of platen seating).
    ga = np.asarray(sim.gauge_axial); gl = np.asarray(sim.gauge_lateral)
    q = sig - confining_stress
    qp = peak - confining_stress
    sel = (np.arange(len(sig)) <= k) & (q > 0.2 * qp) & (q < 0.5 * qp)
    if elastic:
        sel = np.arange(len(sig)) >= len(sig) // 4
    young = np.polyfit(ga[sel], q[sel], 1)[0] if sel.sum() >= 2 else float("nan")
    poisson = np.polyfit(ga[sel], gl[sel], 1)[0] if sel.sum() >= 2 else float("nan")
    info = _info(sim, t0, poisson=float(poisson), young_lsq=float(young), secant_young=_secant(ga, q, k),
                 hydrostatic_steps=int(hydro_steps), specimen=[w, w, 2 * w], ended_by=ended_by,
                 joint_bonds=int(getattr(sim, "n_joint_bonds", 0)))
    return LabResult(float(peak), float(young), float(confining_stress), eps, sig, info)


def _secant(strain, q, k):
    """Secant modulus between 20 and 50 % of the peak deviator q[k] on the pre-peak curve (first
    crossings, linearly interpolated)."""
    qp = q[k]
    out = []
    for f in (0.2, 0.5):
        i = int(np.argmax(q[:k + 1] >= f * qp))
        if i == 0 or q[i] < f * qp:
            return float("nan")
        a = (f * qp - q[i - 1]) / (q[i] - q[i - 1])
        out.append(strain[i - 1] + a * (strain[i] - strain[i - 1]))
    return float(0.3 * qp / (out[1] - out[0])) if out[1] > out[0] else float("nan")


def _hydrostatic(sim, p, area, young_guess, chunk, transits=20, tol=0.02):
    """Ramp the lateral pressure and the platen stress to p together, the platens servo-controlled
    (each chunk they move to close a fraction of the stress error, estimated with young_guess), then
    hold until the platen stress is within `tol` of p and the specimen is at rest."""
    conf = Confinement(p)
    everyone = np.ones(sim.n, bool)
    h = sim.plane_pt[1, 2] - sim.plane_pt[0, 2]
    c = math.sqrt(sim.par[1] / (sim.mass.sum() / (4 / 3 * np.pi * (sim.rad ** 3).sum())))
    transit = max(1, int(h / c / sim.dt))
    n_ramp = max(transits * transit, 4 * chunk)
    done = 0
    s_ax = 0.0
    for it in range(100000):
        target = p * min(1.0, (done + chunk) / n_ramp)
        conf.update(sim, everyone, pressure=target)
        # servo: platen speed to close 30 % of the stress error over this chunk
        h = sim.plane_pt[1, 2] - sim.plane_pt[0, 2]
        vz = 0.3 * (target - s_ax) * h / (2.0 * young_guess * chunk * sim.dt)
        sim.plane_v[0, 2] = vz; sim.plane_v[1, 2] = -vz
        _, pf = sim.run(chunk)
        done += chunk
        s_ax = 0.5 * (pf[0, 2] - pf[1, 2]) / area
        if done >= 2 * n_ramp and abs(s_ax - p) < tol * p \
                and sim.acc[7] < 1e-3 * max(abs(sim.acc[0] + sim.acc[1]), 1e-300):
            break
        if done > 20 * n_ramp:
            break
    sim.plane_v[:] = 0.0
    return done


def brazilian_test(mat, resolution, fidelity="smoke", seed=0, bts_guess=4e6, young_guess=3e9,
                   damping=0.7, transits=30, diameter_diameters=None, joints=None, progress=None):
    """Brazilian disc: axis along y, loaded along z between platens (disc in the box [0, D] x [0, D/2]
    x [0, D], the specimen frame of joint planes)."""
    t0 = time.time()
    nd = diameter_diameters or SPECIMEN_DIAMETERS[fidelity][1]
    D = nd * resolution
    H = 0.5 * D
    spec = PackingSpec(box=(D, H, D), mean_radius=resolution / 2, seed=seed + 1000)
    pk = get_packing(spec)
    rr = np.hypot(pk.pos[:, 0] - D / 2, pk.pos[:, 2] - D / 2)
    keep = rr + pk.radius <= D / 2 + 0.5 * pk.radius
    pos, rad = pk.pos[keep], pk.radius[keep]
    sim = _bonded(mat, pos, rad, damping, False, seed, joints=joints, porosity=pk.porosity)
    zlo = (pos[:, 2] - rad).min(); zhi = (pos[:, 2] + rad).max()
    h0 = zhi - zlo
    # a disc fails at a diametral strain of order 3 BTS / E
    strain_guess = 3 * bts_guess / young_guess
    v = _speed(mat, h0, sim.dt, strain_guess, transits)
    sim.planes([[0, 0, zlo], [0, 0, zhi]], [[0, 0, 1], [0, 0, -1]], [[0, 0, v], [0, 0, -v]])
    chunk = max(20, int(0.01 * strain_guess * h0 / (2 * v) / sim.dt))
    eps, sig, ended_by = _load(sim, h0, None, v, strain_guess, 6 * strain_guess, chunk, bts_dims=(D, H),
                               progress=progress, t0=t0)
    info = _info(sim, t0, specimen=[D, H], joint_bonds=int(getattr(sim, "n_joint_bonds", 0)), ended_by=ended_by)
    return LabResult(float(sig.max()), float("nan"), 0.0, eps, sig, info)


KINDS = ("ucs", "bts", "triaxial")


def _guesses(mat):
    """Expected UCS, BTS and E of a Material (for the platen speed and the strain budget only): E ~ the
    bond modulus times the gamma factor, UCS ~ 4.4 sigma_b, BTS ~ 0.8 sigma_b (layer b's calibration)."""
    from .calibrate import E_OVER_EC
    g = min(E_OVER_EC, key=lambda k: abs(k - mat.bond_range))
    E = mat.bond_modulus * E_OVER_EC[g]
    return 4.4 * mat.bond_tensile_strength, 0.8 * mat.bond_tensile_strength, E


def virtual_test(material, kind, *, confining_stress=0.0, mechanisms=(), resolution, fidelity, seed=0,
                 progress=None):
    """A virtual lab test (docs/mechanisms.md): kind 'ucs', 'bts' or 'triaxial' (the UCS specimen with
    `confining_stress` on its lateral surface, applied before the axial load; a Confinement among the
    mechanisms gives it when `confining_stress` is 0). Moisture and rate scale the bond strengths,
    joints cut the specimen (specimen frame: mechanisms/joints.py), wear has no effect here.
    Returns a LabResult; `young` is the secant modulus between 20 and 50 % of the peak deviator
    (gauge strains), nan for bts."""
    from . import mechanisms as M
    if kind not in KINDS:
        raise ValueError(f"virtual_test: kind {kind!r} is not one of {KINDS}")
    mechs = M.resolve(mechanisms)
    mat = M.apply_material(material, mechs)
    p = float(confining_stress)
    if "confinement" in mechs:
        pm = mechs["confinement"].confining_stress
        if p not in (0.0, pm):
            raise ValueError(f"virtual_test: confining_stress {p:g} Pa and a Confinement of {pm:g} Pa disagree")
        p = pm
    if p < 0.0:
        raise ValueError(f"virtual_test: confining_stress = {p!r} must be >= 0 (compression positive)")
    if kind != "triaxial" and p > 0.0:
        raise ValueError(f"virtual_test: kind {kind!r} with a confining stress of {p:g} Pa: use kind 'triaxial'")
    ucs_g, bts_g, E_g = _guesses(mat)
    joints = mechs.get("joints")
    if kind == "bts":
        r = brazilian_test(mat, resolution, fidelity, seed=seed, bts_guess=bts_g, young_guess=E_g, joints=joints,
                           progress=progress)
    else:
        r = ucs_test(mat, resolution, fidelity, seed=seed, ucs_guess=ucs_g, young_guess=E_g,
                     confining_stress=p, joints=joints, progress=progress)
        r.info["young_lsq"] = r.young
        r.young = r.info["secant_young"]
    r.info.update(kind=kind, mechanisms=M.describe(mechs), resolution=resolution, fidelity=fidelity, seed=seed)
    return r
