"""Moisture: water softens the rock's strengths (docs/mechanisms.md).

femcut's strengths are the Material's `tensile_strength` and `cohesion`; both are multiplied by
K_R^(exponent * saturation), K_R the layer's softening coefficient (saturated UCS / dry UCS; the lab's
strengths are the dry ones), and the fracture energies by its square (_scaling.py), so the model's UCS and
BTS scale by the same factor. Stiffness and friction angle are not scaled.
"""
from __future__ import annotations

import dataclasses

from ._scaling import scaled_strength
from ._validate import check_range


@dataclasses.dataclass(frozen=True)
class Moisture:
    softening_coefficient: float        # K_R, -, in (0, 1]
    saturation: float                   # s, -, in [0, 1] (dry 0, humid 0.5, seepage 0.75, saturated 1)
    exponent: float = 1.0               # theta, -, in [0, 3]

    def __post_init__(self):
        check_range("Moisture", "softening_coefficient", self.softening_coefficient, 0.0, 1.0, lo_open=True)
        check_range("Moisture", "saturation", self.saturation, 0.0, 1.0)
        check_range("Moisture", "exponent", self.exponent, 0.0, 3.0)

    @property
    def factor(self) -> float:
        return float(self.softening_coefficient) ** (float(self.exponent) * float(self.saturation))

    def apply_material(self, material):
        return scaled_strength(material, self.factor)
