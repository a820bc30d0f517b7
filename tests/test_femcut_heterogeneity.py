"""femcut's seeded strength heterogeneity (femcut/heterogeneity.py): the draw, and what it does to a specimen."""
import numpy as np
import pytest
from scipy.special import gamma

import femcut
from femcut.heterogeneity import MAX_ELEMENT_COV, REFERENCE_VOLUME, element_cov, strength_factors, weibull_modulus
from femcut.virtual_tests import VirtualTestSetup, brazilian_test, ucs_test

LAYER_B = dict(density=2750.0, young=3.10e9, poisson=0.22, bts=4.13e6, cohesion=4.70e6, friction_angle_deg=42.52)
N = 200_000


def _cov(x):
    return float(np.std(x) / np.mean(x))


def test_weibull_modulus_gives_the_asked_spread():
    """The table inverts CoV(m)^2 = Gamma(1 + 2/m) / Gamma(1 + 1/m)^2 - 1 to 0.5 % (600 moduli, log-spaced)."""
    for cov in (0.05, 0.2, 0.5, 0.9):
        m = weibull_modulus(cov)
        assert np.sqrt(gamma(1 + 2 / m) / gamma(1 + 1 / m) ** 2 - 1) == pytest.approx(cov, rel=5e-3)


@pytest.mark.parametrize("cov", [0.1, 0.3])
def test_factors_have_mean_one_and_the_spread_of_their_volume(cov):
    """Mean 1 and CoV cov at the reference volume; four times the volume halves the spread (an element averages
    independent pieces); a tiny element is capped at MAX_ELEMENT_COV. 200,000 draws: the sampling error of a mean
    is about cov / 450, of a CoV about 0.3 %; the tolerances are 1 % and 2 %."""
    one = strength_factors(cov, np.full(N, REFERENCE_VOLUME), seed=3)
    assert np.mean(one) == pytest.approx(1.0, abs=0.01)
    assert _cov(one) == pytest.approx(cov, rel=0.02)
    four = strength_factors(cov, np.full(N, 4 * REFERENCE_VOLUME), seed=3)
    assert _cov(four) == pytest.approx(cov / 2, rel=0.02)
    assert element_cov(cov, [1e-6 * REFERENCE_VOLUME])[0] == MAX_ELEMENT_COV
    assert np.all(one > 0.0)


def test_draw_is_set_by_the_seed_and_off_at_zero():
    v = np.full(1000, REFERENCE_VOLUME)
    assert np.array_equal(strength_factors(0.2, v, seed=5), strength_factors(0.2, v, seed=5))
    assert not np.array_equal(strength_factors(0.2, v, seed=5), strength_factors(0.2, v, seed=6))
    assert np.array_equal(strength_factors(0.0, v, seed=5), np.ones(1000))


def test_material_refuses_a_spread_out_of_range():
    with pytest.raises(ValueError, match=r"Material.strength_cov = 1.5 must be in \[0, 1.0\]"):
        femcut.Material.from_lab(**LAYER_B, strength_cov=1.5)


def test_a_heterogeneous_disc_is_weaker_and_its_seed_is_its_specimen():
    """The factors reach the damage law: a Brazilian disc of spread rock splits from its weakest elements along
    the loaded diameter, below the uniform disc's strength (mean-1 factors: a weaker element starts the crack,
    a stronger one does not stop it); one seed is one specimen, another seed another. At coarse (tets of about
    8.7 mm3, each spreading 0.34 x the parameter), 0.8 gave 3.49-3.62 MPa (seeds 0-2) against the uniform 3.80 on
    20 Dec 2026."""
    from femcut.calibrate import virtual_test_setup
    vt, _ = virtual_test_setup("coarse", None)
    uniform = brazilian_test(femcut.Material.from_lab(**LAYER_B), vt).strength
    spread = femcut.Material.from_lab(**LAYER_B, strength_cov=0.8)
    one, again, other = (brazilian_test(spread, vt, seed=s).strength for s in (0, 0, 1))
    assert one == again
    assert one != other
    assert max(one, other) < 0.99 * uniform
