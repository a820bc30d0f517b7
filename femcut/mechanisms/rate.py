"""Rate: strengths grow with the logarithm of the loading rate (docs/mechanisms.md).

femcut's `tensile_strength` and `cohesion` are multiplied by 1 + sensitivity * log10(rate / reference_rate).
The rate is the test condition (the row's loading_rate_mm_s in SI), never the simulated pick speed: the
damage law itself stays rate-free, and the pick speed stays a numerical choice. The fracture energies scale
by the factor's square (_scaling.py); stiffness and friction angle are not scaled.
"""
from __future__ import annotations

import dataclasses
import math

from ._scaling import scaled_strength
from ._validate import check_range


@dataclasses.dataclass(frozen=True)
class Rate:
    loading_rate: float                 # m/s, > 0
    reference_rate: float               # m/s, > 0 (docs: 0.01 mm/s)
    sensitivity: float = 0.05           # theta, per decade, in [0, 0.3]

    def __post_init__(self):
        check_range("Rate", "loading_rate", self.loading_rate, 0.0, math.inf, lo_open=True, hi_open=True)
        check_range("Rate", "reference_rate", self.reference_rate, 0.0, math.inf, lo_open=True, hi_open=True)
        check_range("Rate", "sensitivity", self.sensitivity, 0.0, 0.3)
        f = self.factor
        if not f > 0.0:
            raise ValueError(f"Rate: strength factor 1 + {self.sensitivity:g} log10({self.loading_rate:g} / "
                             f"{self.reference_rate:g}) = {f:g} must be > 0 (loading_rate too far below "
                             f"reference_rate for this sensitivity)")

    @property
    def factor(self) -> float:
        return 1.0 + float(self.sensitivity) * math.log10(float(self.loading_rate) / float(self.reference_rate))

    def apply_material(self, material):
        return scaled_strength(material, self.factor)
