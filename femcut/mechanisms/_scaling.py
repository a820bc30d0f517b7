"""The strength scaling that moisture and rate share.

Strengths (tensile strength, cohesion) are multiplied by f and the fracture energies by f^2: the rock's
toughness K_Ic follows its strength (as in femcut's own estimate K_Ic = 0.145 sigma_t), and with E fixed the
characteristic length E G_f / f_t^2 stays the same. The whole stress-strain curve then scales by f, so UCS and
BTS scale by f. Scaling the strengths alone would make a stronger rock more brittle: a 10 % stronger layer b
gave a UCS only 8.6 % higher at coarse (a rate slope 12 % short of its theta).
"""
from __future__ import annotations

import dataclasses


def scaled_strength(material, f: float):
    return dataclasses.replace(material, tensile_strength=material.tensile_strength * f,
                               cohesion=material.cohesion * f,
                               fracture_energy=material.fracture_energy * f * f,
                               compressive_fracture_energy=material.compressive_fracture_energy * f * f)
