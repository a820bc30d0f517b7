"""Moisture: water softens the rock. Bond strengths (bond_tensile_strength, bond_cohesion) are
multiplied by K_R^(exponent * saturation), K_R the layer's softening coefficient (saturated UCS over
dry UCS) and saturation s (dry 0, humid 0.5, seepage 0.75, saturated 1; docs/mechanisms.md).
Stiffness, friction and everything else stay as they are, so the UCS and BTS scale by the factor
(both are homogeneous of degree 1 in the two bond strengths at fixed geometry)."""
from __future__ import annotations

from dataclasses import dataclass, replace

from ._check import in_range


@dataclass(frozen=True)
class Moisture:
    softening_coefficient: float   # K_R, -, in (0, 1]
    saturation: float              # s, -, in [0, 1]
    exponent: float = 1.0          # theta, -, in [0, 3]

    def __post_init__(self):
        in_range("Moisture", "softening_coefficient", self.softening_coefficient, 0.0, 1.0, low_open=True)
        in_range("Moisture", "saturation", self.saturation, 0.0, 1.0)
        in_range("Moisture", "exponent", self.exponent, 0.0, 3.0)

    @property
    def strength_factor(self):
        return self.softening_coefficient ** (self.exponent * self.saturation)

    def apply_material(self, material):
        f = self.strength_factor
        return replace(material, bond_tensile_strength=material.bond_tensile_strength * f,
                       bond_cohesion=material.bond_cohesion * f)
