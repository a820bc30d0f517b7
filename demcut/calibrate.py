"""Calibration: fit contact/bond modulus, bond tensile strength and cohesion (and, for high UCS/BTS
targets, the interaction range and the bond moment contribution) to a layer's UCS, BTS and E with
virtual UCS and Brazilian tests.

Scaling used (exact for a linear-elastic-brittle bonded model at fixed geometry and dimensionless
parameters): E ~ contact & bond modulus; UCS and BTS are homogeneous of degree 1 in (sigma_b, c_b), so
UCS/BTS depends only on the dimensionless parameters: c_b / sigma_b = q, the moment contribution beta,
the interaction range gamma (and kn/ks, friction). Each iteration (1) rescales the moduli by
E_target / E, (2) moves the ratio knob towards the target UCS/BTS by a secant step in log space,
(3) rescales both strengths by BTS_target / BTS (bonds that soften: by its power 1 / p, p measured between
the last two trials, `level_exponent`).

The ratio knob (measured with benchmarks/dem_ratio_explore.py, coarse, q = 12: UCS/BTS 5.5 at
gamma 1.2 / beta 1, 8.8 at gamma 1.2 / beta 0.4, 7.7 at gamma 1.5 / beta 1, 10.6 at gamma 1.5 / beta 0.4,
11.9 at gamma 1.8 / beta 1):
- gamma (chosen once from the target): bonding near, not only touching, neighbours raises the
  coordination number, i.e. grain interlocking (Scholtes & Donze 2013); 1.2 up to UCS/BTS 8, 1.5 up
  to 10.5, else 1.8 (each step costs about twice the bonds).
- q = c_b / sigma_b while the UCS is still limited by bond shear (low targets, beta = 1);
- then beta, the share of the bending/twisting moment in the peak bond stress (q held at its
  bound): in compression bonds break mostly by bending of the grain chains, in the Brazilian test by
  stretching, so a smaller beta lifts the UCS far more than the BTS. It is bounded below by 0.4:
  below that the ratio falls again (the bonds stop breaking in compression at all and failure turns
  into the frictional sliding of the few that do).
Beyond what the knob reaches (aD needs 17.9), the closest achieved is reported in `notes`.
With flat-joint bonds (Material.bond_law "flat_joint") the moment factor stays 1 and gamma 1.2, and q is the
only ratio knob (`flat_joint_start`).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from .params import Material
from .trials import Journal, journal_key
from .virtual_tests import ucs_test, brazilian_test, SPECIMEN_DIAMETERS

ITERATIONS = {"smoke": 2, "coarse": 6, "paper": 5}
Q_BOUNDS = (0.3, 12.0)           # c_b / sigma_b searched within this range
BETA_BOUNDS = (0.4, 1.0)         # moment contribution searched within this range
# interaction range by target UCS/BTS, and the macro E / E_c it gives (both from the exploration)
RANGE_BY_RATIO = ((8.0, 1.2), (10.5, 1.5), (math.inf, 1.8))
E_OVER_EC = {1.2: 0.99, 1.5: 1.94, 1.8: 5.27}
# default sensitivities (same exploration): d log(UCS/BTS) / d log(beta), d log BTS / d log beta
SLOPE_BETA = -0.52
BTS_SLOPE_BETA = -0.45
# UCS/BTS at beta = 1 and q at its bound, by gamma (where the beta phase starts)
RATIO_BETA1 = {1.2: 5.5, 1.5: 7.7, 1.8: 11.9}


def interaction_range_for(ratio):
    return next(g for r, g in RANGE_BY_RATIO if ratio <= r)
TOLERANCE = 0.10                 # UCS and BTS within 10 % (issue 3 target at coarse fidelity)
PHI_TOLERANCE_DEG = 1.5          # the fitted friction angle within 1.5 deg (one seed's triaxial scatter is ~1 deg)
PHI_TRIALS = 5
PHI_B_BOUNDS = (0.0, 70.0)       # the bonds' friction angle searched within this range, deg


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


def start_material(density, young, ucs, bts, bond_law="parallel_bond"):
    """Generic start: Table 5 scaled by the layer's E and BTS relative to layer b's (E 3.10 GPa,
    BTS 4.13 MPa, UCS 21.35 MPa); interaction range from the target UCS/BTS; c/sigma scaled by the
    UCS/BTS ratio, or at its bound with the moment contribution from the default sensitivity when
    the ratio is above what beta = 1 reaches. With flat-joint bonds: `flat_joint_start`."""
    if bond_law == "flat_joint":
        return flat_joint_start(density, young, ucs, bts)
    b = table5_material(density)
    ratio = ucs / bts
    g = interaction_range_for(ratio)
    se = young / 3.10e9 * E_OVER_EC[1.2] / E_OVER_EC[g]
    st = bts / 4.13e6
    q = (11.0 / 7.0) * ratio / (21.35 / 4.13)
    beta = 1.0
    if ratio > RATIO_BETA1[g]:
        q = Q_BOUNDS[1]
        beta = min(max((ratio / RATIO_BETA1[g]) ** (1.0 / SLOPE_BETA), BETA_BOUNDS[0]), BETA_BOUNDS[1])
        st *= beta ** (-BTS_SLOPE_BETA)
    q = min(q, Q_BOUNDS[1])
    return replace(b, contact_modulus=b.contact_modulus * se, bond_modulus=b.bond_modulus * se,
                   bond_tensile_strength=7e6 * st, bond_cohesion=7e6 * st * q, bond_range=g,
                   moment_contribution=beta)


# Flat-joint bonds (mechanisms/flat_joint.py; benchmarks/dem_flat_joint.py coarse, Table 5 with sigma_b 7 MPa):
# UCS/BTS 6.17 at q = 4 and 8.36 at q = 12 with gamma 1.2, no more at gamma 1.5 (7.64), so the range stays 1.2
# and q is the only knob; BTS / sigma_b 1.13 at q = 4, 1.44 at q = 12.
FLAT_JOINT_RANGE = 1.2
FLAT_JOINT_RATIO_Q4 = 6.17
FLAT_JOINT_SLOPE_Q = math.log(8.36 / 6.17) / math.log(3.0)
FLAT_JOINT_BTS_PER_SIGMA = 1.3


def flat_joint_start(density, young, ucs, bts):
    """Start with flat-joint bonds: Table 5's moduli scaled by E as the parallel bond's at gamma 1.2, the moment
    factor 1, c_b / sigma_b from the measured sensitivity of UCS/BTS to it (within Q_BOUNDS), sigma_b from
    BTS / sigma_b."""
    b = table5_material(density)
    se = young / 3.10e9
    q = 4.0 * (ucs / bts / FLAT_JOINT_RATIO_Q4) ** (1.0 / FLAT_JOINT_SLOPE_Q)
    q = min(max(q, Q_BOUNDS[0]), Q_BOUNDS[1])
    st = bts / FLAT_JOINT_BTS_PER_SIGMA
    return replace(b, contact_modulus=b.contact_modulus * se, bond_modulus=b.bond_modulus * se,
                   bond_tensile_strength=st, bond_cohesion=st * q, bond_range=FLAT_JOINT_RANGE,
                   moment_contribution=1.0, bond_law="flat_joint")


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity,
              seed=0, progress=None, start=None, max_iterations=None, journal=None, fracture_energy=None,
              fit_friction_angle=False):
    """`journal`: a file path where finished trials are kept, so that an interrupted calibration resumes
    (trials.py); it is removed when the calibration finishes. `fracture_energy`: the rock's G (J/m2); given,
    the bonds soften with it (mechanisms/softening.py) in the virtual tests and in the calibrated Material;
    None keeps the start's (brittle bonds unless the start says otherwise). `fit_friction_angle`: after UCS,
    BTS and E, the bonds' friction angle is fitted to `friction_angle_deg` with a virtual triaxial
    (`fit_bond_friction`); otherwise it stays the start's (Table 5: 20 deg) and the friction angle is not a
    target."""
    t0 = time.time()
    mat = start if start is not None else start_material(density, young, ucs, bts)
    mat = replace(mat, density=density)
    if fracture_energy is not None:
        mat = replace(mat, fracture_energy=fracture_energy)
    n_it = max_iterations or ITERATIONS[fidelity]
    trials = Journal(journal, journal_key(density=density, young=young, poisson=poisson, ucs=ucs, bts=bts,
                                          cohesion=cohesion, friction_angle_deg=friction_angle_deg,
                                          resolution=resolution, fidelity=fidelity, seed=seed, start=start,
                                          n_it=n_it, fracture_energy=fracture_energy,
                                          # trials journalled before a test could load past its strain budget
                                          # hold truncated strengths
                                          test_end="peak passed"))
    its = []
    best = None
    target_ratio = ucs / bts
    for it in range(n_it):
        u, b = trials.recorded(it, mat) or (None, None)
        if u is None:
            u = ucs_test(mat, resolution, fidelity, seed=seed, ucs_guess=ucs, young_guess=young)
            b = brazilian_test(mat, resolution, fidelity, seed=seed, bts_guess=bts, young_guess=young)
            trials.add(it, mat, {**{k: getattr(u, k) for k in ("strength", "young", "n_particles", "wall_s")},
                                 "ended_by": _ended_by(u)},
                       {**{k: getattr(b, k) for k in ("strength", "n_particles", "wall_s")},
                        "ended_by": _ended_by(b)})
        rec = {"iteration": it, "contact_modulus": mat.contact_modulus, "bond_modulus": mat.bond_modulus,
               "moment_contribution": mat.moment_contribution, "bond_range": mat.bond_range,
               "bond_tensile_strength": mat.bond_tensile_strength, "bond_cohesion": mat.bond_cohesion,
               "ucs": u.strength, "bts": b.strength, "young": u.young,
               "ucs_particles": u.n_particles, "bts_particles": b.n_particles,
               "ucs_ended_by": _ended_by(u), "bts_ended_by": _ended_by(b),
               "wall_s": u.wall_s + b.wall_s}
        its.append(rec)
        err = max(abs(u.strength / ucs - 1), abs(b.strength / bts - 1))
        if best is None or err < best[0]:
            best = (err, mat, {"ucs": u.strength, "bts": b.strength, "young": u.young}, rec)
        if progress is not None:
            # (no pick force in a calibration: the peak UCS platen load in N is reported instead)
            progress(it + 1, n_it, 0.0, u.strength * (SPECIMEN_DIAMETERS[fidelity][0] * resolution) ** 2,
                     time.time() - t0)
        # stop well inside the 10 % target (the specimen-to-specimen scatter at coarse is a few %)
        if err < 0.06 and abs(u.young / young - 1) < 0.06:
            break
        # (1) moduli
        se = young / u.young if u.young > 0 and math.isfinite(u.young) else 1.0
        # (2) ratio knob: q while beta = 1 and q is inside its bounds, else beta (q at its bound);
        # secant in log space on the last two iterations that moved the same knob, else the
        # default sensitivity
        q = mat.bond_cohesion / mat.bond_tensile_strength
        beta = mat.moment_contribution
        r = u.strength / b.strength
        # a flat joint's moment factor stays 1: its elements carry the moment (mechanisms/flat_joint.py)
        flat = mat.bond_law == "flat_joint"
        beta_phase = not flat and (beta < BETA_BOUNDS[1] or (q >= Q_BOUNDS[1] * 0.999 and r < target_ratio))
        p = its[-2] if len(its) >= 2 else None
        if beta_phase:
            slope = SLOPE_BETA
            if p is not None and p["ucs"] > 0:
                b0 = p["moment_contribution"]
                q0 = p["bond_cohesion"] / p["bond_tensile_strength"]
                if abs(math.log(beta / b0)) > 1e-3 and abs(math.log(q / q0)) < 1e-3:
                    sl = math.log(r / (p["ucs"] / p["bts"])) / math.log(beta / b0)
                    if -3 < sl < -0.1:
                        slope = sl
            beta_new = min(max(beta * math.exp(math.log(target_ratio / r) / slope), BETA_BOUNDS[0]),
                           BETA_BOUNDS[1])
            q_new = q
            if beta_new >= BETA_BOUNDS[1] and r > target_ratio:
                # back to the q knob
                q_new = q * math.exp(math.log(target_ratio / r) / 0.5)
        else:
            slope = FLAT_JOINT_SLOPE_Q if flat else 0.5
            if p is not None:
                q0 = p["bond_cohesion"] / p["bond_tensile_strength"]
                r0 = p["ucs"] / p["bts"]
                if abs(math.log(q / q0)) > 1e-3 and r0 > 0 and p["moment_contribution"] == beta:
                    sl = math.log(r / r0) / math.log(q / q0)
                    if 0.05 < sl < 3:
                        slope = sl
            q_new = q * math.exp(math.log(target_ratio / r) / slope)
            beta_new = beta
            if q_new > Q_BOUNDS[1] and r < target_ratio and not flat:
                # the cohesion alone cannot lift UCS/BTS further: start on the moment contribution
                beta_new = min(max((target_ratio / r) ** (1.0 / SLOPE_BETA), BETA_BOUNDS[0]), BETA_BOUNDS[1])
        q_new = min(max(q_new, Q_BOUNDS[0]), Q_BOUNDS[1])
        # (3) strength level: BTS is governed mostly by sigma_b (and rises as beta falls); keep the
        # predicted BTS on target
        p_level = level_exponent(its, mat.fracture_energy)
        level = (mat.bond_tensile_strength * bts / b.strength if p_level == 1.0
                 else mat.bond_tensile_strength * (bts / b.strength) ** (1.0 / p_level))
        st = level * (beta_new / beta) ** (-BTS_SLOPE_BETA)
        rec["level_exponent"] = p_level
        mat = replace(mat, contact_modulus=mat.contact_modulus * se, bond_modulus=mat.bond_modulus * se,
                      bond_tensile_strength=st, bond_cohesion=st * q_new, moment_contribution=beta_new)
    err, mat_best, ach, rec_best = best
    notes = [f"the chosen trial's {name} test ended at its {rec_best[name + '_ended_by'].replace('_', ' ')} "
             f"before the specimen failed: its {name.upper()} is a lower bound"
             for name in ("ucs", "bts") if rec_best[name + "_ended_by"] not in ("failure", "strain_budget")]
    phi_trials = []
    if fit_friction_angle:
        mat_best, phi_trials = fit_bond_friction(mat_best, ach["ucs"], ucs, friction_angle_deg, resolution, fidelity,
                                                 seed=seed, young=young)
        # the strengths the material now has (the bonds' friction moves them little: the check says how little)
        u = ucs_test(mat_best, resolution, fidelity, seed=seed, ucs_guess=ucs, young_guess=young)
        b = brazilian_test(mat_best, resolution, fidelity, seed=seed, bts_guess=bts, young_guess=young)
        ach = {"ucs": u.strength, "bts": b.strength, "young": u.young,
               "friction_angle_deg": phi_trials[-1]["friction_angle_deg"]}
        err = max(abs(u.strength / ucs - 1), abs(b.strength / bts - 1))
        if abs(ach["friction_angle_deg"] - friction_angle_deg) > PHI_TOLERANCE_DEG:
            notes.append("friction angle %.1f deg after %d triaxial trials, target %.1f"
                         % (ach["friction_angle_deg"], len(phi_trials), friction_angle_deg))
    trials.finish()
    r_best = ach["ucs"] / ach["bts"]
    if abs(r_best / target_ratio - 1) > TOLERANCE:
        knobs = ("moment contribution 1 (flat joints)" if mat_best.bond_law == "flat_joint"
                 else "moment contribution in %s" % (BETA_BOUNDS,))
        notes.append("target UCS/BTS %.2f not reached: closest %.2f (sphere bonded models saturate in "
                     "UCS/BTS; interaction range %.2f, c_b/sigma_b searched in %s, %s)"
                     % (target_ratio, r_best, mat_best.bond_range, Q_BOUNDS, knobs))
    if err > TOLERANCE:
        notes.append("UCS/BTS misfit after %d iterations: max relative error %.1f %%" % (len(its), 100 * err))
    its += phi_trials
    return Calibration(material=mat_best, achieved=ach, iterations=its, notes="; ".join(notes),
                       wall_s=time.time() - t0,
                       targets={"ucs": ucs, "bts": bts, "young": young, "poisson": poisson,
                                "cohesion": cohesion, "friction_angle_deg": friction_angle_deg,
                                "resolution": resolution, "fidelity": fidelity, "seed": seed,
                                "fracture_energy": fracture_energy})


LEVEL_EXPONENT_BOUNDS = (0.5, 1.0)


def level_exponent(its, fracture_energy):
    """p in BTS ~ sigma_b^p, for step (3). Brittle bonds: 1, exactly (the tests are rate-free and elastic up to
    each bond's peak). Bonds that soften with a fixed fracture energy G are not: a weaker bond stretches further
    before it lets go (its softening length grows as G / sigma_b), so the BTS falls less than the bond strength
    (aD: bonds 2.3 times weaker, BTS 1.7 times lower) and a step of BTS_target / BTS undershoots, again and
    again. Then p is measured between the last two trials (the BTS corrected for the change of beta by its
    default sensitivity), if they moved the bond strength by 5 % or more; 1 until then. It is bounded below by
    0.5: over bU's softening fit it ran from 0.09 between its first two trials to 0.74 between later ones, and a
    step taken with the first would have overshot its level fourfold."""
    if not fracture_energy or len(its) < 2:
        return 1.0
    a, b = its[-2], its[-1]
    d_st = math.log(b["bond_tensile_strength"] / a["bond_tensile_strength"])
    if abs(d_st) < 0.05 or a["bts"] <= 0 or b["bts"] <= 0:
        return 1.0
    d_bts = math.log(b["bts"] / a["bts"]) - BTS_SLOPE_BETA * math.log(b["moment_contribution"] / a["moment_contribution"])
    return min(max(d_bts / d_st, LEVEL_EXPONENT_BOUNDS[0]), LEVEL_EXPONENT_BOUNDS[1])


def _ended_by(result):
    """How a virtual test ended (virtual_tests._load), from a LabResult or a journalled trial."""
    info = getattr(result, "info", None)
    return info["ended_by"] if info is not None else getattr(result, "ended_by", "failure")


def fit_bond_friction(mat, ucs_model, ucs_target, friction_angle_deg, resolution, fidelity, *, seed=0, young=3e9,
                      max_trials=PHI_TRIALS):
    """(material, trials): the bonds' friction angle phi_b fitted so that a virtual triaxial at sigma3 = UCS / 2
    gives the target friction angle, read as the lab reads it: phi = asin((k - 1) / (k + 1)) with k the slope
    (sigma1 - UCS) / sigma3 from the model's own UCS `ucs_model`.

    Why phi_b: the peak of a confined bonded packing is its bonds' shear failure, c_b - sigma_n tan(phi_b), so
    phi_b sets how the peak grows with the confinement, and it leaves the UCS and the BTS almost where they are
    (layer b at coarse, phi_b 20 -> 35 deg: UCS 22.61 -> 22.61 MPa, BTS 4.20 -> 4.20 MPa, phi 38.2 -> 42.3 deg:
    benchmarks/dem_phi_sensitivity.py). The grain friction and the rolling resistance barely move it; calibrated
    with rougher grains the bonds come out weaker in shear and the friction angle falls
    (benchmarks/dem_rolling.py). A secant step on tan(phi_b) against k, from a first step of 15 deg."""
    sigma3 = 0.5 * ucs_target
    k_target = (1 + math.sin(math.radians(friction_angle_deg))) / (1 - math.sin(math.radians(friction_angle_deg)))
    trials = []
    lo, hi = PHI_B_BOUNDS
    best = None
    for n in range(max_trials):
        r = ucs_test(mat, resolution, fidelity, seed=seed, ucs_guess=ucs_target, young_guess=young,
                     confining_stress=sigma3)
        k = (r.strength - ucs_model) / sigma3
        phi = math.degrees(math.asin(min(max((k - 1) / (k + 1), -1.0), 1.0)))
        trials.append({"iteration": f"phi{n}", "bond_friction_angle_deg": mat.bond_friction_angle_deg,
                       "confining_stress": sigma3, "triaxial_peak": r.strength, "k": k, "friction_angle_deg": phi,
                       "ended_by": _ended_by(r), "wall_s": r.wall_s})
        if best is None or abs(phi - friction_angle_deg) < abs(best[1]["friction_angle_deg"] - friction_angle_deg):
            best = (mat, trials[-1])
        if abs(phi - friction_angle_deg) <= PHI_TOLERANCE_DEG:
            break
        t = math.tan(math.radians(mat.bond_friction_angle_deg))
        if len(trials) >= 2 and trials[-1]["k"] != trials[-2]["k"]:
            t0 = math.tan(math.radians(trials[-2]["bond_friction_angle_deg"]))
            slope = (trials[-1]["k"] - trials[-2]["k"]) / (t - t0)
            t_new = t + (k_target - k) / slope if slope > 0 else math.inf
        else:
            t_new = math.tan(math.radians(mat.bond_friction_angle_deg + math.copysign(15.0, k_target - k)))
        phi_b = min(max(math.degrees(math.atan(t_new)) if math.isfinite(t_new) else hi, lo), hi)
        if phi_b == mat.bond_friction_angle_deg:
            break
        mat = replace(mat, bond_friction_angle_deg=phi_b)
    mat, last = best
    # the trial list ends with the chosen material's
    trials.append(dict(last, iteration="phi"))
    return mat, trials


def material_from_micro_properties(micro, targets=None):
    """Start Material from Table 5-style micro-properties (compare passes them in SI when the study
    gives them, e.g. layer b): the effective modulus is used for both contacts and bonds."""
    return Material(density=micro.get("density", 2740.0), contact_modulus=micro["effective_modulus"],
                    bond_modulus=micro["effective_modulus"], stiffness_ratio=micro["stiffness_ratio"],
                    friction=micro["friction_coefficient"],
                    bond_friction_angle_deg=micro["bond_friction_angle_deg"],
                    bond_cohesion=micro["bond_cohesion"], bond_tensile_strength=micro["bond_tensile_strength"])
