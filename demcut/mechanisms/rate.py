"""Rate: strength grows with the loading rate. Bond strengths (bond_tensile_strength, bond_cohesion)
are multiplied by 1 + sensitivity * log10(loading_rate / reference_rate). The rate is the test's
loading rate (the row's `loading_rate_mm_s`, in m/s here), never the simulated pick or platen speed,
which is a numerical choice (docs/mechanisms.md). The factor must stay > 0."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ._check import in_range


@dataclass(frozen=True)
class Rate:
    loading_rate: float            # m/s, > 0
    reference_rate: float          # m/s, > 0 (1e-5 m/s: a standard UCS test)
    sensitivity: float = 0.05      # theta, per decade, in [0, 0.3]

    def __post_init__(self):
        in_range("Rate", "loading_rate", self.loading_rate, 0.0, 100.0, low_open=True, unit="m/s")
        in_range("Rate", "reference_rate", self.reference_rate, 0.0, 100.0, low_open=True, unit="m/s")
        in_range("Rate", "sensitivity", self.sensitivity, 0.0, 0.3)
        f = self.strength_factor
        if not f > 0.0:
            raise ValueError(f"Rate: strength factor 1 + sensitivity * log10(loading_rate / reference_rate) = "
                             f"{f:.4g} (sensitivity {self.sensitivity:g}, loading_rate {self.loading_rate:g}, "
                             f"reference_rate {self.reference_rate:g}) must be > 0")

    @property
    def strength_factor(self):
        return 1.0 + self.sensitivity * math.log10(self.loading_rate / self.reference_rate)

    def apply_material(self, material):
        f = self.strength_factor
        return replace(material, bond_tensile_strength=material.bond_tensile_strength * f,
                       bond_cohesion=material.bond_cohesion * f)
