"""Eq. 1-4 recovered from synthetic lab data made with known UCS, BTS, c and phi."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from compare import lab


@settings(max_examples=60, deadline=None)
@given(c=st.floats(1e6, 50e6), phi=st.floats(10.0, 65.0), seed=st.integers(0, 1000))
def test_triaxial_fit_recovers_c_and_phi(c, phi, seed):
    k = (1 + math.sin(math.radians(phi))) / (1 - math.sin(math.radians(phi)))
    sigma0 = 2 * c * math.cos(math.radians(phi)) / (1 - math.sin(math.radians(phi)))
    s3 = np.array([0.0, 2e6, 5e6, 10e6, 15e6])
    rng = np.random.default_rng(seed)
    s1 = sigma0 + k * s3 + rng.normal(0, 1e-9 * sigma0, s3.size)   # noise far below what the fit resolves
    fit = lab.triaxial_fit(s3, s1)
    assert fit.friction_angle_deg == pytest.approx(phi, abs=1e-6)
    assert fit.cohesion == pytest.approx(c, rel=1e-6)
    assert fit.sigma0 == pytest.approx(lab.mohr_coulomb_ucs(c, phi), rel=1e-6)
    assert fit.r_squared > 0.999999


def test_ucs_and_bts_of_lab_specimens():
    # a 50 mm cylinder failing at 41.92 kN has UCS 21.35 MPa (layer b); a 50 x 25 mm disc at 8.11 kN has BTS 4.13 MPa
    assert lab.ucs_of_cylinder(41.92e3, 0.05) == pytest.approx(21.35e6, rel=1e-3)
    assert lab.brazilian_tensile_strength(8.11e3, 0.05, 0.025) == pytest.approx(4.13e6, rel=1e-3)
    assert lab.ucs(1000.0, 0.5) == 2000.0


def test_friction_angle_needs_slope_above_one():
    with pytest.raises(ValueError):
        lab.friction_angle_deg(0.9)


def test_consistency_of_the_papers_c_and_phi(study):
    # the paper's (c, phi) reproduce its UCS to 0.1 % for four layers; aD's imply 4.8 % less
    for name, layer in study.layers.items():
        implied, rel = lab.strength_consistency(layer.ucs_mpa, layer.cohesion_mpa, layer.friction_angle_deg)
        if name == "aD":
            assert rel == pytest.approx(-0.048, abs=0.002)
        else:
            assert abs(rel) < 0.002, name
