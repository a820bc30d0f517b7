"""Statistics of repeated specimens: mean, sample standard deviation, 95 % confidence interval of the mean."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats as _st


@dataclass(frozen=True)
class Sample:
    n: int
    mean: float
    std: float                 # sample standard deviation (n - 1)
    ci95: tuple                # Student-t interval of the mean
    cv: float                  # coefficient of variation std / mean

    @property
    def half_width(self):
        return (self.ci95[1] - self.ci95[0]) / 2.0


def describe(values):
    x = np.asarray(values, dtype=float)
    n = x.size
    if n == 0:                 # a layer with no measured specimens: nothing to describe, said as such
        return Sample(0, math.nan, math.nan, (math.nan, math.nan), math.nan)
    mean = float(x.mean())
    if n == 1:
        return Sample(1, mean, math.nan, (math.nan, math.nan), math.nan)
    std = float(x.std(ddof=1))
    half = float(_st.t.ppf(0.975, n - 1)) * std / math.sqrt(n)
    return Sample(n, mean, std, (mean - half, mean + half), std / mean if mean else math.nan)
