"""femcut's calibration set-up: the Brazilian strip's half-angle is an input of the calibration and of the
virtual tests (a study's [model] fem_brazilian_strip_deg), and a wider strip spreads the disc's load."""
import pytest

import femcut
from femcut.calibrate import FIDELITY_TESTS, virtual_test_setup
from femcut.material import Material


def test_strip_half_angle_replaces_only_the_strip():
    vt, n = virtual_test_setup("smoke", 12.0)
    base, n0 = FIDELITY_TESTS["smoke"]
    assert vt.strip_half_angle_deg == 12.0 and n == n0
    assert vt == type(base)(**{**base.__dict__, "strip_half_angle_deg": 12.0})
    assert virtual_test_setup("smoke") == FIDELITY_TESTS["smoke"]
    for bad in (0.0, -3.0, 50.0):
        with pytest.raises(ValueError, match=r"bts_strip_half_angle_deg = .*: expected a number in \(0, 45\] deg"):
            virtual_test_setup("smoke", bad)


def test_a_wider_strip_lets_the_disc_carry_more_before_it_breaks():
    """The same rock (tensile strength 4.13 MPa) on the smoke disc: loaded over +-6 deg it breaks at an Eq. 2
    stress of 4.09 MPa, from under its strips; over +-12 deg at 4.41 MPa (measured 2026-12-19), nearer the
    centre's own strength over the Hondros factor (4.13 / 0.97 = 4.26). 3 %: the smoke mesh's failure sequence."""
    rock = Material.from_lab(density=2750, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                             friction_angle_deg=42.5)
    narrow = femcut.virtual_test(rock, "bts", resolution=1e-3, fidelity="smoke")
    wide = femcut.virtual_test(rock, "bts", resolution=1e-3, fidelity="smoke", bts_strip_half_angle_deg=12.0)
    assert wide.peak > 1.05 * narrow.peak
    assert wide.peak == pytest.approx(4.41e6, rel=0.03) and narrow.peak == pytest.approx(4.09e6, rel=0.03)
