"""The grains' normal dashpot (demcut/mechanisms/contact_damping.py): a bonded pair rings down as the exact
two-mass oscillator with that damping ratio, a colliding pair never sticks, the energy account closes, zeta = 0
changes nothing, and a ratio out of range is refused by name."""
from dataclasses import replace

import numpy as np
import pytest

from demcut import Material
from demcut.engine import Simulation, material_par
from demcut.mechanisms.contact_damping import restitution
from demcut.params import IndentationSetup, LinearCutSetup

R = 1e-3
DENSITY = 2700.0


def _pair(zeta, *, bonded, gap=0.0, speed=0.0):
    """Two 1 mm grains on the x axis, no local damping; grain 1 moves at +speed along x (apart if > 0)."""
    sim = Simulation(np.array([[0.0, 0, 0], [2 * R + gap, 0, 0]]), np.array([R, R]), DENSITY,
                     material_par(Material(), damping=0.0, contact_damping=zeta))
    if bonded:
        sim.bond(pairs=np.array([[0, 1]]), tensile=1e12, cohesion=1e12)
    else:
        sim.rebuild()
    # a twentieth of the step the runs take: the pair's own normal mode is the stiffest one there, and at the
    # runs' step it would be sampled about six times a period
    sim.dt = sim.critical_dt() / 20
    sim.vel[1, 0] = speed
    return sim


def _ring(zeta, n_steps):
    """The bonded pair's stretch d - d0, step by step, after a push apart."""
    sim = _pair(zeta, bonded=True, speed=0.1)
    out = np.empty(n_steps)
    for s in range(n_steps):
        sim.run(1)
        out[s] = sim.pos[1, 0] - sim.pos[0, 0] - 2 * R
    return sim, out


def _peaks(x):
    i = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > 0))[0] + 1
    return x[i], i


@pytest.mark.parametrize("zeta", [0.05, 0.1, 0.2])
def test_bonded_pair_rings_down_at_the_oscillators_decrement(zeta):
    """Successive stretch maxima of a freely ringing bond fall by exp(-2 pi zeta / sqrt(1 - zeta^2)) per
    period, the exact decrement of m_eff x'' + c x' + k x = 0 with c = 2 zeta sqrt(k m_eff). 2 % on the
    ratio: the leapfrog step (about 1/130 of the period here) shifts the decrement by O((omega dt)^2)."""
    sim, x = _ring(zeta, 400)
    peaks, _ = _peaks(x)
    assert peaks.size >= 3
    measured = peaks[1] / peaks[0]
    exact = np.exp(-2 * np.pi * zeta / np.sqrt(1 - zeta ** 2))
    assert measured == pytest.approx(exact, rel=0.02)


def test_energy_account_closes_with_the_dashpot():
    """The push's kinetic energy = what the bond stores + kinetic + what the dashpot took (the 'damping'
    account), to 0.5 %. The dashpot damps the relative motion only: after eleven periods it has taken the
    relative motion's half of the push (2 %), and the pair's centre of mass keeps the other half."""
    sim, _ = _ring(0.1, 1500)
    e = sim.energy_balance()
    given = 0.5 * sim.mass[1] * 0.1 ** 2
    assert e["strain"] + e["kinetic"] + e["damping"] == pytest.approx(given, rel=0.005)
    assert e["damping"] == pytest.approx(0.5 * given, rel=0.02)
    assert e["kinetic"] == pytest.approx(0.5 * given, rel=0.02)


@pytest.mark.parametrize("zeta", [0.1, 0.2])
def test_colliding_pair_rebounds_slower_and_never_pulls(zeta):
    """Two grains that meet and part: the dashpot never turns the contact's force into a pull, and the
    restitution is the damped oscillator's, exp(-pi zeta / sqrt(1 - zeta^2)), raised a little by the cap, which
    stops the dashpot from holding the pair back at the end of the contact (measured 0.744 and 0.572 against
    0.729 and 0.527; without the dashpot it would be 1)."""
    sim = _pair(zeta, bonded=False, gap=1e-6, speed=-0.1)
    pulls = 0
    for _ in range(20000):
        sim.run(1)
        f = sim.force_out[1, 0]          # on grain 1, along +x: a push apart is > 0
        pulls += f < -1e-12
        if sim.pos[1, 0] - sim.pos[0, 0] > 2 * R + 1e-6:
            break
    e = (sim.vel[1, 0] - sim.vel[0, 0]) / 0.1
    assert pulls == 0
    assert restitution(zeta) - 0.01 < e < restitution(zeta) + 0.06


def test_no_dashpot_changes_nothing():
    a = _ring(0.0, 400)[1]
    sim = Simulation(np.array([[0.0, 0, 0], [2 * R, 0, 0]]), np.array([R, R]), DENSITY,
                     material_par(Material(), damping=0.0))
    sim.bond(pairs=np.array([[0, 1]]), tensile=1e12, cohesion=1e12)
    sim.dt = sim.critical_dt() / 20
    sim.vel[1, 0] = 0.1
    b = np.empty(400)
    for s in range(400):
        sim.run(1)
        b[s] = sim.pos[1, 0] - sim.pos[0, 0] - 2 * R
    np.testing.assert_array_equal(a, b)
    peaks, _ = _peaks(a)
    assert peaks[-1] == pytest.approx(peaks[0], rel=1e-3)       # undamped


@pytest.mark.parametrize("cls", [IndentationSetup, LinearCutSetup])
def test_contact_damping_out_of_range_is_refused(cls):
    with pytest.raises(ValueError, match=rf"{cls.__name__}\.contact_damping = 0\.3 is outside the allowed range "
                                         r"\[0, 0\.2\]"):
        cls(contact_damping=0.3)
    assert cls(contact_damping=0.2).contact_damping == 0.2
