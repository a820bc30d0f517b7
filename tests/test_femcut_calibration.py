"""femcut's calibration set-up: the Brazilian strip's half-angle is an input of the calibration and of the
virtual tests (a study's [model] fem_brazilian_strip_deg), and a wider strip spreads the disc's load."""
import dataclasses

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


def test_a_disc_that_spends_more_than_the_rocks_fracture_energy_is_a_problem_of_the_fit():
    """Past the crack-band limit 2 E G_f / ft^2 an element's softening is kept just above its onset, and it spends
    more than G_f: 1.1 x at the limit itself, and h / h_max x 1.1 beyond. A toughness-governed BTS goes as sqrt(G),
    so the fit is refused once sqrt(ratio) - 1 passes the 10 % acceptance."""
    from femcut.calibrate import band_energy_ratio, fit_problems

    vt, _ = virtual_test_setup("coarse")
    rock = Material.from_lab(density=2750, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                             friction_angle_deg=42.5)
    limit = rock.max_element_size
    assert band_energy_ratio(rock, 0.5 * limit) == pytest.approx(1.0, rel=1e-12)
    assert band_energy_ratio(rock, limit) == pytest.approx(1.1, rel=1e-12)
    assert band_energy_ratio(rock, 3.0 * limit) == pytest.approx(3.3, rel=1e-12)
    assert fit_problems(rock, vt, 4.13e6) == ()
    # layer b's fit at K_Ic 0.3 MPa m^0.5 (2026-12-25): the tensile strength ran to 20.4 MPa for a BTS of 4.13
    ran_off = Material(**{**rock.__dict__, "tensile_strength": 20.36e6, "fracture_energy": 27.63})
    (problem,) = fit_problems(ran_off, vt, 4.13e6)
    assert "Brazilian disc's 2.5 mm elements spend 6.6" in problem and "4.9 x the BTS" in problem
    # the acceptance edge: sqrt(1.21) - 1 = 10 %
    edge = 1.21 / 1.1 * rock.max_element_size
    assert fit_problems(rock, dataclasses.replace(vt, bts_element=0.99 * edge), 4.13e6) == ()
    assert fit_problems(rock, dataclasses.replace(vt, bts_element=1.01 * edge), 4.13e6) != ()


def test_a_fit_whose_disc_cannot_spend_the_rocks_toughness_says_so():
    """Layer b at K_Ic 0.15 MPa m^0.5 on the smoke disc (3.5 mm elements, past the crack-band limit): the fit
    must not pass as a model of the rock, whatever its errors (4 s)."""
    g = 0.15e6 ** 2 * (1 - 0.22 ** 2) / 3.1e9
    cal = femcut.calibrate(density=2750, young=3.1e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.7e6,
                           friction_angle_deg=42.5, resolution=2e-3, fidelity="smoke", fracture_energy=g)
    (problem,) = cal.problems
    assert "does not identify the tensile strength" in problem and "NOT a model of the rock" in cal.notes
    # the same rock with the BTS estimate of its toughness is fitted without a problem
    fine = femcut.calibrate(density=2750, young=3.1e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.7e6,
                            friction_angle_deg=42.5, resolution=2e-3, fidelity="smoke")
    assert fine.problems == ()
