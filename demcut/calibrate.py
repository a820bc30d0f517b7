"""Calibration: fit contact/bond modulus, bond tensile strength and cohesion to a layer's UCS, BTS
and E with virtual UCS and Brazilian tests.

Scaling used (exact for a linear-elastic-brittle bonded model at fixed geometry and c/sigma ratio):
E ~ contact & bond modulus; UCS and BTS are homogeneous of degree 1 in (sigma_b, c_b). So each
iteration (1) rescales the moduli by E_target / E, (2) moves the ratio q = c_b / sigma_b by a secant
step in log space towards the target UCS/BTS, (3) rescales both strengths by BTS_target / BTS (and
the UCS through the ratio). The ratio is bounded: if the target UCS/BTS is beyond what the model
reaches (sphere models saturate; aD needs 17.9), the closest achieved is reported in `notes`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace, asdict

import numpy as np

from .params import Material
from .virtual_tests import ucs_test, brazilian_test, SPECIMEN_DIAMETERS

ITERATIONS = {"smoke": 2, "coarse": 6, "paper": 5}
Q_BOUNDS = (0.3, 12.0)           # c_b / sigma_b searched within this range
TOLERANCE = 0.10                 # UCS and BTS within 10 % (issue 3 target at coarse fidelity)


@dataclass
class Calibration:
    material: Material
    achieved: dict
    iterations: list = field(default_factory=list)
    notes: str = ""
    wall_s: float = 0.0
    targets: dict = field(default_factory=dict)


def table5_material(density=2740.0):
    """Seed paper Table 5 (layer b) as a Material."""
    return Material(density=density, contact_modulus=3.0e9, stiffness_ratio=2.0, friction=0.2,
                    bond_modulus=3.0e9, bond_tensile_strength=7e6, bond_cohesion=11e6,
                    bond_friction_angle_deg=20.0)


def _start(density, young, ucs, bts):
    """Generic start: Table 5 scaled by the layer's E and BTS relative to layer b's (E 3.10 GPa,
    BTS 4.13 MPa, UCS 21.35 MPa); c/sigma scaled by the UCS/BTS ratio."""
    b = table5_material(density)
    se = young / 3.10e9
    st = bts / 4.13e6
    q = (11.0 / 7.0) * (ucs / bts) / (21.35 / 4.13)
    return replace(b, contact_modulus=b.contact_modulus * se, bond_modulus=b.bond_modulus * se,
                   bond_tensile_strength=7e6 * st, bond_cohesion=7e6 * st * q)


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity,
              seed=0, progress=None, start=None, max_iterations=None):
    t0 = time.time()
    mat = start if start is not None else _start(density, young, ucs, bts)
    mat = replace(mat, density=density)
    n_it = max_iterations or ITERATIONS[fidelity]
    its = []
    best = None
    target_ratio = ucs / bts
    for it in range(n_it):
        u = ucs_test(mat, resolution, fidelity, seed=seed, ucs_guess=ucs, young_guess=young)
        b = brazilian_test(mat, resolution, fidelity, seed=seed, bts_guess=bts, young_guess=young)
        rec = {"iteration": it, "contact_modulus": mat.contact_modulus, "bond_modulus": mat.bond_modulus,
               "moment_contribution": mat.moment_contribution,
               "bond_tensile_strength": mat.bond_tensile_strength, "bond_cohesion": mat.bond_cohesion,
               "ucs": u.strength, "bts": b.strength, "young": u.young,
               "ucs_particles": u.n_particles, "bts_particles": b.n_particles,
               "wall_s": u.wall_s + b.wall_s}
        its.append(rec)
        err = max(abs(u.strength / ucs - 1), abs(b.strength / bts - 1))
        if best is None or err < best[0]:
            best = (err, mat, {"ucs": u.strength, "bts": b.strength, "young": u.young})
        if progress is not None:
            # (no pick force in a calibration: the peak UCS platen load in N is reported instead)
            progress(it + 1, n_it, 0.0, u.strength * (SPECIMEN_DIAMETERS[fidelity][0] * resolution) ** 2,
                     time.time() - t0)
        if err < 0.03 and abs(u.young / young - 1) < 0.05:
            break
        # (1) moduli
        se = young / u.young if u.young > 0 and math.isfinite(u.young) else 1.0
        # (2) ratio: secant in log(q) on log(UCS/BTS) using the last two iterations, else a
        # default sensitivity d log(ratio) / d log(q) = 0.5
        q = mat.bond_cohesion / mat.bond_tensile_strength
        r = u.strength / b.strength
        slope = 0.5
        if len(its) >= 2:
            p = its[-2]
            q0 = p["bond_cohesion"] / p["bond_tensile_strength"]
            r0 = p["ucs"] / p["bts"]
            if abs(math.log(q / q0)) > 1e-3 and r0 > 0 and p["moment_contribution"] == mat.moment_contribution:
                s = math.log(r / r0) / math.log(q / q0)
                if 0.05 < s < 3:
                    slope = s
        q_new = q * math.exp(math.log(target_ratio / r) / slope)
        beta = mat.moment_contribution
        if q_new > Q_BOUNDS[1] and r < target_ratio:
            # the cohesion alone cannot lift UCS/BTS further: lower the moment contribution (bonds
            # that fail less by bending under compression raise UCS much more than BTS)
            beta = max(0.05, 0.4 * beta)
        q_new = min(max(q_new, Q_BOUNDS[0]), Q_BOUNDS[1])
        # (3) strength level: BTS is governed mostly by sigma_b; keep the predicted BTS on target
        ratio_gain = (q_new / q) ** 0.0
        st = mat.bond_tensile_strength * bts / b.strength / ratio_gain
        mat = replace(mat, contact_modulus=mat.contact_modulus * se, bond_modulus=mat.bond_modulus * se,
                      bond_tensile_strength=st, bond_cohesion=st * q_new, moment_contribution=beta)
    err, mat_best, ach = best
    notes = []
    r_best = ach["ucs"] / ach["bts"]
    if abs(r_best / target_ratio - 1) > TOLERANCE:
        notes.append("target UCS/BTS %.2f not reached: closest %.2f (sphere bonded models saturate in "
                     "UCS/BTS; c_b/sigma_b searched in %s)" % (target_ratio, r_best, Q_BOUNDS))
    if err > TOLERANCE:
        notes.append("UCS/BTS misfit after %d iterations: max relative error %.1f %%" % (len(its), 100 * err))
    return Calibration(material=mat_best, achieved=ach, iterations=its, notes="; ".join(notes),
                       wall_s=time.time() - t0,
                       targets={"ucs": ucs, "bts": bts, "young": young, "poisson": poisson,
                                "cohesion": cohesion, "friction_angle_deg": friction_angle_deg,
                                "resolution": resolution, "fidelity": fidelity, "seed": seed})


def material_from_micro_properties(micro, targets=None):
    """Start Material from Table 5-style micro-properties (compare passes them in SI when the study
    gives them, e.g. layer b): the effective modulus is used for both contacts and bonds."""
    return Material(density=micro.get("density", 2740.0), contact_modulus=micro["effective_modulus"],
                    bond_modulus=micro["effective_modulus"], stiffness_ratio=micro["stiffness_ratio"],
                    friction=micro["friction_coefficient"],
                    bond_friction_angle_deg=micro["bond_friction_angle_deg"],
                    bond_cohesion=micro["bond_cohesion"], bond_tensile_strength=micro["bond_tensile_strength"])
