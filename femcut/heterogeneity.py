"""Seeded strength heterogeneity: every element's strengths times one factor of mean 1 drawn from a Weibull law.

Rock is not uniform at the scale of a pick's tip: grains, pores and micro-cracks make some millimetres weaker
than others, and a crack starts from the weakest one near the peak stress. A uniform mesh has no weak spot, so
its cracks start where the smooth stress field puts them and its fracture pattern is symmetric. Here each
element's tensile strength and cohesion are multiplied by one factor (`Material.strength_cov`, off at 0).

The parameter is the coefficient of variation of the strength of a reference volume of rock,
`REFERENCE_VOLUME` = 1 mm3, so that it is a property of the rock and not of the mesh. An element of volume V
averages V / V0 independent pieces of that size, so its own factor has the coefficient of variation
cov sqrt(V0 / V) (capped at `MAX_ELEMENT_COV`): the 6 mm elements of the coarse UCS cylinder barely vary, the
cutting zone's elements vary most. The factor follows a Weibull law (the usual law of rock strength, the
'homogeneity index' m of RFPA-type models) whose modulus gives that coefficient of variation, scaled to mean 1.

The draw is numpy's `default_rng` from the run's seed and a stream number of its own (independent of the
joints' offset draw), over the elements in the mesh's own numbering: the same seed and mesh give the same rock.
"""
from __future__ import annotations

import numpy as np
from scipy.special import gamma

REFERENCE_VOLUME = 1e-9      # m3: the rock volume whose strength has the coefficient of variation `strength_cov`
MAX_ELEMENT_COV = 1.0        # an element's factor never varies more than an exponential law (Weibull m = 1)
STREAM = 0x4E7               # the draw's stream, beside the run's seed
_MODULI = np.geomspace(1.0, 400.0, 600)
_COVS = np.sqrt(gamma(1.0 + 2.0 / _MODULI) / gamma(1.0 + 1.0 / _MODULI) ** 2 - 1.0)   # falls with m


def weibull_modulus(cov):
    """Weibull modulus m whose coefficient of variation is `cov` (array), from a table of m in [1, 400]."""
    cov = np.clip(np.asarray(cov, float), _COVS[-1], _COVS[0])
    return np.interp(np.log(cov), np.log(_COVS[::-1]), _MODULI[::-1])


def element_cov(cov, volumes):
    """Each element's coefficient of variation: cov sqrt(V0 / V), at most MAX_ELEMENT_COV."""
    return np.minimum(cov * np.sqrt(REFERENCE_VOLUME / np.asarray(volumes, float)), MAX_ELEMENT_COV)


def strength_factors(cov, volumes, seed) -> np.ndarray:
    """One strength factor per element (mean 1), or ones for cov = 0."""
    volumes = np.asarray(volumes, float)
    if cov == 0.0:
        return np.ones(volumes.size)
    m = weibull_modulus(element_cov(cov, volumes))
    rng = np.random.default_rng([int(seed), STREAM])
    # Weibull of modulus m and mean 1: scale 1 / Gamma(1 + 1/m), from one uniform draw per element
    return (-np.log1p(-rng.random(volumes.size))) ** (1.0 / m) / gamma(1.0 + 1.0 / m)
