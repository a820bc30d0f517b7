"""Reductions of the conventional rock tests, Eq. 1-4 of the reference study, and their consistency.

Inputs and outputs in SI unless a name says otherwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def ucs(peak_load, area):
    """Eq. 1: uniaxial compressive strength = P_max / A."""
    return peak_load / area


def ucs_of_cylinder(peak_load, diameter):
    return ucs(peak_load, math.pi * diameter ** 2 / 4.0)


def brazilian_tensile_strength(peak_load, diameter, thickness):
    """Eq. 2: sigma_t = 2 P_max / (pi D H) for a disc of diameter D and thickness H."""
    return 2.0 * peak_load / (math.pi * diameter * thickness)


def friction_angle_deg(k):
    """Eq. 3: phi = asin((k - 1)/(k + 1)), k the slope of sigma1 against sigma3."""
    if not k > 1.0:
        raise ValueError(f"triaxial slope k = {k!r}: must exceed 1 for a positive friction angle")
    return math.degrees(math.asin((k - 1.0) / (k + 1.0)))


def cohesion(sigma0, phi_deg):
    """Eq. 4: c = sigma0 (1 - sin phi) / (2 cos phi), sigma0 the intercept of sigma1 against sigma3."""
    phi = math.radians(phi_deg)
    return sigma0 * (1.0 - math.sin(phi)) / (2.0 * math.cos(phi))


def mohr_coulomb_ucs(c, phi_deg):
    """The UCS that (c, phi) imply: 2 c cos phi / (1 - sin phi) (the fit's intercept sigma0)."""
    phi = math.radians(phi_deg)
    return 2.0 * c * math.cos(phi) / (1.0 - math.sin(phi))


@dataclass(frozen=True)
class TriaxialFit:
    sigma0: float          # intercept, the fit's UCS
    k: float               # slope
    friction_angle_deg: float
    cohesion: float
    r_squared: float
    n: int


def triaxial_fit(sigma3, sigma1):
    """Least-squares line sigma1 = sigma0 + k sigma3 through triaxial peaks, then Eq. 3 and 4."""
    s3 = np.asarray(sigma3, dtype=float)
    s1 = np.asarray(sigma1, dtype=float)
    if s3.shape != s1.shape or s3.size < 2:
        raise ValueError("triaxial fit needs at least two (sigma3, sigma1) pairs of equal length")
    if np.ptp(s3) <= 0:
        raise ValueError("triaxial fit needs at least two different confining stresses")
    k, sigma0 = np.polyfit(s3, s1, 1)
    pred = sigma0 + k * s3
    ss_res = float(np.sum((s1 - pred) ** 2))
    ss_tot = float(np.sum((s1 - s1.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    phi = friction_angle_deg(k)
    return TriaxialFit(float(sigma0), float(k), phi, cohesion(sigma0, phi), r2, int(s3.size))


def strength_consistency(ucs_measured, c, phi_deg):
    """How far the UCS implied by a layer's (c, phi) is from its measured UCS.

    Returns (implied UCS, relative difference implied/measured - 1). The paper's c and phi come from
    triaxial fits; their intercept should reproduce the uniaxial test if the envelope is linear down to
    sigma3 = 0.
    """
    implied = mohr_coulomb_ucs(c, phi_deg)
    return implied, implied / ucs_measured - 1.0
