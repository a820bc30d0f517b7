"""Fit the damage model to the lab's UCS, BTS and E with the virtual tests.

Three parameters, three targets, each mostly governed by one of them: E by the Young's modulus (the P1
cylinder with frictionless platens is homogeneous, its slope is E), UCS by the cohesion (the
Drucker-Prager onset in uniaxial compression is 2 c cos(phi) / (1 - sin(phi)), phi kept at the lab's),
BTS by the tensile strength (Rankine onset at the disc centre, shifted by the softening and the strip
load). A multiplicative fixed-point update on each converges in a few iterations. G_f follows ft through
the K_Ic correlation unless it is given (`fracture_energy` in `start`).
"""
from __future__ import annotations

import dataclasses
import time

from .material import DEFAULT_GC_OVER_GF, Material, fracture_energy_estimate
from .virtual_tests import VirtualTestSetup, brazilian_test, ucs_test

FIDELITY_TESTS = {
    "smoke": (VirtualTestSetup(ucs_element=8e-3, bts_element=3.5e-3, transits=15.0), 3),
    "coarse": (VirtualTestSetup(ucs_element=6e-3, bts_element=2.5e-3, transits=25.0), 6),
    "paper": (VirtualTestSetup(ucs_element=5e-3, bts_element=1.5e-3, transits=30.0), 8),
}


@dataclasses.dataclass
class Calibration:
    material: Material
    achieved: dict
    iterations: list
    notes: str
    wall_s: float
    targets: dict = dataclasses.field(default_factory=dict)


def calibrate(*, density, young, poisson, ucs, bts, cohesion, friction_angle_deg, resolution, fidelity,
              seed=0, progress=None, start=None, tolerance=0.03, keep_fracture_energy=False) -> Calibration:
    t0 = time.perf_counter()
    vt, max_iter = FIDELITY_TESTS[fidelity]
    mat = start or Material.from_lab(density=density, young=young, poisson=poisson, bts=bts, cohesion=cohesion,
                                     friction_angle_deg=friction_angle_deg)
    gc_ratio = mat.compressive_fracture_energy / mat.fracture_energy if mat.fracture_energy else DEFAULT_GC_OVER_GF
    targets = {"ucs": float(ucs), "bts": float(bts), "young": float(young)}
    iterations, best, best_err = [], None, float("inf")
    for it in range(max_iter):
        u = ucs_test(mat, vt)
        b = brazilian_test(mat, vt)
        got = {"ucs": u.strength, "bts": b.strength, "young": u.young}
        err = {k: got[k] / targets[k] - 1.0 for k in targets}
        iterations.append({"iteration": it, "young": mat.young, "tensile_strength": mat.tensile_strength,
                           "cohesion": mat.cohesion, "fracture_energy": mat.fracture_energy, **got,
                           "steps": u.steps + b.steps})
        worst = max(abs(e) for e in err.values())
        if worst < best_err:
            best, best_err = (mat, got), worst
        if progress:
            progress(it + 1, max_iter, 0.0, worst, time.perf_counter() - t0)
        if worst <= tolerance:
            break
        new_ft = mat.tensile_strength * targets["bts"] / got["bts"]
        new_e = mat.young * targets["young"] / got["young"]
        gf = mat.fracture_energy if keep_fracture_energy else fracture_energy_estimate(new_ft, new_e, poisson)
        mat = dataclasses.replace(mat, young=new_e, tensile_strength=new_ft,
                                  cohesion=mat.cohesion * targets["ucs"] / got["ucs"], fracture_energy=gf,
                                  compressive_fracture_energy=gc_ratio * gf)
    mat, got = best
    notes = (f"fidelity {fidelity}: UCS cylinder {vt.diameter * 1e3:.0f}x{vt.ucs_height * 1e3:.0f} mm at "
             f"{vt.ucs_element * 1e3:.1f} mm, Brazilian disc {vt.diameter * 1e3:.0f}x{vt.bts_thickness * 1e3:.0f} mm "
             f"at {vt.bts_element * 1e3:.1f} mm; worst relative error {best_err:.3f} after {len(iterations)} "
             f"iterations. Cutting-zone resolution {resolution * 1e3:.2f} mm is carried by the crack band.")
    if best_err > 0.10:
        notes += " Target of 10 % NOT reached."
    return Calibration(material=mat, achieved=got, iterations=iterations, notes=notes,
                       wall_s=time.perf_counter() - t0, targets=targets)
