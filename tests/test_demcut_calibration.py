"""Calibration: strengths scale with bond strengths (what the fit relies on), and the smoke fit
of layer b from Table 5 lands near Table 3 (slow: coarse fidelity hits 10 %)."""
from dataclasses import replace

import pytest

from demcut import calibrate, table5_material
from demcut.virtual_tests import brazilian_test


def test_bts_scales_with_bond_strengths():
    # BTS is homogeneous of degree 1 in (sigma_b, c_b) at fixed geometry: doubling both doubles
    # it; 10 % for the discrete failure sequence of a ~400-particle disc
    m = table5_material()
    a = brazilian_test(m, 2e-3, "smoke", bts_guess=4e6, young_guess=3e9)
    m2 = replace(m, bond_tensile_strength=2 * m.bond_tensile_strength, bond_cohesion=2 * m.bond_cohesion)
    b = brazilian_test(m2, 2e-3, "smoke", bts_guess=8e6, young_guess=3e9)
    assert abs(b.strength / a.strength / 2 - 1) < 0.10



def test_a_disc_stronger_than_its_guess_is_loaded_to_its_real_peak():
    """A calibration passes its targets as the tests' guesses, so a trial material far stronger than the target
    (aD's start: BTS 64 MPa against 8) must still be loaded past its peak. The guess sets the platen speed and a
    strain budget; a disc guessed at a twelfth of its strength used to stop at the budget and report 2.4 MPa
    for a 5.9 MPa disc. Bound 5 %: the slower loading's own effect at smoke is 3 % (5.72 against 5.87 MPa)."""
    m = table5_material()
    right = brazilian_test(m, 1e-3, "smoke", bts_guess=4.13e6, young_guess=3.1e9)
    low = brazilian_test(m, 1e-3, "smoke", bts_guess=0.5e6, young_guess=3.1e9)
    assert abs(low.peak / right.peak - 1) < 0.05, (low.peak, right.peak)
    assert right.info["ended_by"] == low.info["ended_by"] == "failure", (right.info, low.info)
    # an elastic test has no failure: it ends at its strain limit, and says so
    from demcut.virtual_tests import ucs_test
    assert ucs_test(m, 2e-3, "smoke", elastic=True, max_strain=1e-3).info["ended_by"] == "strain_limit"

def test_smoke_calibration_layer_b():
    c = calibrate(density=2750, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
                  friction_angle_deg=42.52, resolution=2e-3, fidelity="smoke", start=table5_material(2750))
    assert len(c.iterations) >= 1
    # smoke: 2 iterations on 2 mm particles, BTS within 20 % and E within 15 %
    assert abs(c.achieved["bts"] / 4.13e6 - 1) < 0.20, c.iterations
    assert abs(c.achieved["young"] / 3.10e9 - 1) < 0.15, c.iterations
    from demcut import Material
    import dataclasses
    assert Material(**dataclasses.asdict(c.material)) == c.material


@pytest.mark.slow
def test_coarse_calibration_layer_b():
    c = calibrate(density=2750, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
                  friction_angle_deg=42.52, resolution=1e-3, fidelity="coarse", start=table5_material(2750))
    assert abs(c.achieved["ucs"] / 21.35e6 - 1) < 0.10, c.iterations
    assert abs(c.achieved["bts"] / 4.13e6 - 1) < 0.10, c.iterations


def test_bond_friction_fit_moves_the_triaxial_friction_angle_to_the_target():
    """The fourth target ([model] dem_bond_friction = "fitted"): from Table 5's phi_b = 20 deg the smoke prism of
    layer b reads phi ~32 deg at sigma3 = UCS / 2 (lab 42.5); two trials of the fit raise phi_b and the friction
    angle the triaxial reads, and the material returned is the trial closest to the target."""
    from demcut.calibrate import fit_bond_friction
    from demcut.virtual_tests import ucs_test
    m = replace(table5_material(2750), bond_tensile_strength=4.87e6, bond_cohesion=18.6e6)
    ucs = ucs_test(m, 2e-3, "smoke", ucs_guess=21e6, young_guess=3.1e9).strength
    fitted, trials = fit_bond_friction(m, ucs, 21.35e6, 42.52, 2e-3, "smoke", young=3.1e9, max_trials=2)
    phis = [t["friction_angle_deg"] for t in trials[:2]]
    assert trials[0]["bond_friction_angle_deg"] == 20.0 and trials[1]["bond_friction_angle_deg"] == 35.0
    assert phis[1] > phis[0] + 2.0, trials
    assert fitted.bond_friction_angle_deg == 35.0 and trials[-1]["friction_angle_deg"] == phis[1]


def test_softening_bonds_step_the_level_by_the_measured_exponent():
    """Brittle bonds scale the BTS in proportion (p = 1, whatever the trials). Bonds that soften at a fixed
    fracture energy do not, and the level step uses p measured between the last two trials: on a synthetic rock
    with BTS = sigma_b^0.6 the next trial lands on the target, where a proportional step would land 2.3 times
    below it in sigma_b."""
    from demcut.calibrate import level_exponent, LEVEL_EXPONENT_BOUNDS

    def trial(st, beta=0.8):
        return {"bond_tensile_strength": st, "moment_contribution": beta, "bts": st ** 0.6}
    its = [trial(4.0), trial(2.0)]
    assert level_exponent(its, 0.0) == 1.0
    p = level_exponent(its, 50.0)
    assert p == pytest.approx(0.6, rel=1e-12)
    target = 1.0
    st_next = 2.0 * (target / its[-1]["bts"]) ** (1.0 / p)
    assert st_next ** 0.6 == pytest.approx(target, rel=1e-12)
    # too small a move of the bond strength to measure p: proportional
    assert level_exponent([trial(2.0), trial(2.05)], 50.0) == 1.0
    # a change of beta alone is not read as a level exponent: its default sensitivity is taken off first
    from demcut.calibrate import BTS_SLOPE_BETA
    a = trial(4.0, 0.8)
    b = {**trial(2.0, 0.5), "bts": 2.0 ** 0.6 * (0.5 / 0.8) ** BTS_SLOPE_BETA}
    assert level_exponent([a, b], 50.0) == pytest.approx(0.6, rel=1e-12)
    # a BTS that does not move at all is bounded, not divided by
    assert level_exponent([trial(4.0), {**trial(2.0), "bts": 4.0 ** 0.6}], 50.0) == LEVEL_EXPONENT_BOUNDS[0]
