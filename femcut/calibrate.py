"""Fit the damage model to the lab's UCS, BTS and E with the virtual tests.

Three parameters, three targets, each mostly governed by one of them: E by the Young's modulus (the P1
cylinder with frictionless platens is homogeneous, its slope is E), UCS by the cohesion (the
Drucker-Prager onset in uniaxial compression is 2 c cos(phi) / (1 - sin(phi)), phi kept at the lab's),
BTS by the tensile strength (Rankine onset at the disc centre, shifted by the softening and the strip
load). A multiplicative fixed-point update on each converges in a few iterations. G_f is the estimate
from the lab's sigma_t and E (K_Ic = 0.145 sigma_t) unless `fracture_energy` (or `start`) gives it;
it is held fixed during the fit, and G_c keeps its ratio to it.
"""
from __future__ import annotations

import dataclasses
import math
import time

from .damage import band_failure_strain
from .material import Material
from .trials import Journal, journal_key
from .virtual_tests import VirtualTestSetup, brazilian_test, ucs_test

FIDELITY_TESTS = {
    "smoke": (VirtualTestSetup(ucs_element=8e-3, bts_element=3.5e-3, transits=25.0), 3),
    "coarse": (VirtualTestSetup(ucs_element=6e-3, bts_element=2.5e-3, transits=25.0), 6),
    "paper": (VirtualTestSetup(ucs_element=5e-3, bts_element=1.5e-3, transits=30.0), 8),
}


def virtual_test_setup(fidelity, bts_strip_half_angle_deg=None):
    """(VirtualTestSetup, iteration budget) of a fidelity, with the Brazilian strip's half-angle if given.

    A disc loaded over +-6 deg (about two 2.5 mm rim elements at coarse) fails from under its strips before its
    centre's tension reaches the rock's: layer b's fit needs a tensile strength of 5.36 MPa for a BTS of 4.04,
    and 11.75 MPa with the crushed rock kept (crushed_keeps_pressure). Over +-12 deg the fits land at 3.84 and
    3.80 MPa (femcut/README.md, benchmarks/fem_bts_strip.py)."""
    vt, max_iter = FIDELITY_TESTS[fidelity]
    if bts_strip_half_angle_deg is not None:
        if not 0.0 < bts_strip_half_angle_deg <= 45.0:
            raise ValueError(f"bts_strip_half_angle_deg = {bts_strip_half_angle_deg!r}: expected a number in (0, 45] deg")
        vt = dataclasses.replace(vt, strip_half_angle_deg=float(bts_strip_half_angle_deg))
    return vt, max_iter


@dataclasses.dataclass
class Calibration:
    material: Material
    achieved: dict
    iterations: list
    notes: str
    wall_s: float
    targets: dict = dataclasses.field(default_factory=dict)
    problems: tuple = ()


# A calibration meets its targets within this (compare's tolerance at coarse fidelity).
ACCEPTANCE = 0.10


def band_energy_ratio(material: Material, element_size: float) -> float:
    """The fracture energy an element of this size spends on a tensile crack, over the material's G_f.

    1 up to about the crack-band limit (Material.max_element_size). Beyond it the softening would snap back, so
    `band_failure_strain` keeps it just above the onset, and the element spends more than G_f."""
    ft, young, gf = material.tensile_strength, material.young, material.fracture_energy
    e0 = ft / young
    ef = band_failure_strain(gf, ft, element_size, e0)
    return element_size * young * e0 * (ef - 0.5 * e0) / gf


def fit_problems(material: Material, vt: VirtualTestSetup, bts: float) -> tuple:
    """Why a fitted material does not stand for the rock, even where it meets the targets.

    The BTS identifies the tensile strength only while the disc's elements spend the rock's fracture energy. With
    a low toughness (or a coarse disc) they spend more, the disc grows stronger than the rock, and the fit answers
    with a tensile strength that has no bound (layer b at K_Ic 0.15 MPa m^0.5: 765 MPa for a BTS of 4.13).
    Where the disc's strength is governed by toughness it goes as sqrt(G), so an excess r of fracture energy
    moves the BTS by at most sqrt(r) - 1; it is a problem past the calibration's acceptance."""
    ratio = band_energy_ratio(material, vt.bts_element)
    if math.sqrt(ratio) - 1.0 <= ACCEPTANCE:
        return ()
    return (f"the Brazilian disc's {vt.bts_element * 1e3:.1f} mm elements spend {ratio:.2f} x the fracture energy "
            f"{material.fracture_energy:.3g} J/m2 (crack-band limit {material.max_element_size * 1e3:.3g} mm), so the "
            f"BTS does not identify the tensile strength: fitted {material.tensile_strength / 1e6:.3g} MPa, "
            f"{material.tensile_strength / bts:.1f} x the BTS. A finer disc (fidelity) or a higher toughness would fit it",)


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity,
              seed=0, progress=None, start=None, tolerance=0.03, fracture_energy=None, journal=None,
              bts_strip_half_angle_deg=None) -> Calibration:
    """`journal`: a file path where finished trials are kept, so that an interrupted calibration resumes
    (trials.py); it is removed when the calibration finishes. `bts_strip_half_angle_deg`: the Brazilian disc's
    loaded arc (`virtual_test_setup`; None: the fidelity's, 6 deg)."""
    t0 = time.perf_counter()
    vt, max_iter = virtual_test_setup(fidelity, bts_strip_half_angle_deg)
    trials = Journal(journal, journal_key(density=density, young=young, poisson=poisson, ucs=ucs, bts=bts,
                                          cohesion=cohesion, friction_angle_deg=friction_angle_deg, vt=vt,
                                          max_iter=max_iter, start=start, tolerance=tolerance, seed=seed,
                                          fracture_energy=fracture_energy))
    mat = start or Material.from_lab(density=density, young=young, poisson=poisson, bts=bts, cohesion=cohesion,
                                     friction_angle_deg=friction_angle_deg)
    if fracture_energy is not None:  # G_f given: G_c keeps its ratio to it
        ratio = mat.compressive_fracture_energy / mat.fracture_energy
        mat = dataclasses.replace(mat, fracture_energy=fracture_energy,
                                  compressive_fracture_energy=ratio * fracture_energy)
    targets = {"ucs": float(ucs), "bts": float(bts), "young": float(young)}
    iterations, best, best_err = [], None, float("inf")
    for it in range(max_iter):
        u, b = trials.recorded(it, mat) or (None, None)
        if u is None:
            u, b = ucs_test(mat, vt, seed=seed), brazilian_test(mat, vt, seed=seed)
            trials.add(it, mat, {"strength": u.strength, "young": u.young, "steps": u.steps},
                       {"strength": b.strength, "steps": b.steps})
        got = {"ucs": u.strength, "bts": b.strength, "young": u.young}
        err = {k: got[k] / targets[k] - 1.0 for k in targets}
        iterations.append({"iteration": it, "param_young": mat.young, "param_tensile_strength": mat.tensile_strength,
                           "param_cohesion": mat.cohesion, "param_fracture_energy": mat.fracture_energy,
                           **{f"achieved_{k}": v for k, v in got.items()}, "steps": u.steps + b.steps})
        worst = max(abs(e) for e in err.values())
        if worst < best_err:
            best, best_err = (mat, got), worst
        if progress:
            progress(it + 1, max_iter, 0.0, worst, time.perf_counter() - t0)
        if worst <= tolerance:
            break
        # BTS answers ft less than one to one when shear damage near the strips shares the work (layer b:
        # about 0.3): a secant on log(BTS) vs log(ft) from the last two trials, clipped to [0.2, 1.5].
        slope = 1.0
        if len(iterations) >= 2:
            p0, p1 = iterations[-2], iterations[-1]
            dl = math.log(p1["param_tensile_strength"] / p0["param_tensile_strength"])
            if abs(dl) > 1e-6:
                slope = min(1.5, max(0.2, math.log(p1["achieved_bts"] / p0["achieved_bts"]) / dl))
        # G_f stays at its estimate from the lab's sigma_t and E (a property of the rock, not of the fit)
        mat = dataclasses.replace(mat, young=mat.young * targets["young"] / got["young"],
                                  tensile_strength=mat.tensile_strength * (targets["bts"] / got["bts"]) ** (1 / slope),
                                  cohesion=mat.cohesion * targets["ucs"] / got["ucs"])
    mat, got = best
    trials.finish()
    notes = (f"fidelity {fidelity}: UCS cylinder {vt.diameter * 1e3:.0f}x{vt.ucs_height * 1e3:.0f} mm at "
             f"{vt.ucs_element * 1e3:.1f} mm, Brazilian disc {vt.diameter * 1e3:.0f}x{vt.bts_thickness * 1e3:.0f} mm "
             f"at {vt.bts_element * 1e3:.1f} mm; worst relative error {best_err:.3f} after {len(iterations)} "
             f"iterations. Cutting-zone resolution {resolution * 1e3:.2f} mm is carried by the crack band.")
    if best_err > ACCEPTANCE:
        notes += f" Target of {ACCEPTANCE:.0%} NOT reached."
    problems = fit_problems(mat, vt, float(bts))
    for problem in problems:
        notes += f" NOT a model of the rock: {problem}."
    return Calibration(material=mat, achieved=got, iterations=iterations, notes=notes,
                       wall_s=time.perf_counter() - t0, targets=targets, problems=problems)
