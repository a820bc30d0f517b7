"""Rolling resistance at contacts (demcut/mechanisms/rolling.py): two touching grains rolled over each other carry
the elastic-plastic rolling moment (spring k_r = 2.25 k_n mu_r^2 R_r^2, capped at mu_r R_r F_n), keep it through a
contact-list rebuild and forget it when they part, the energy account closes with it, and with mu_r = 0 nothing
changes."""
from dataclasses import replace

import numpy as np
import pytest

from demcut import Material, laws
from demcut.engine import Simulation, material_par

R = 1e-3
OVERLAP = 1e-5


def _rolled_pair(mu_r, spin=50.0):
    """Two unbonded 1 mm grains touching along x (overlap 1e-5 m); grain 0 spins +spin about y and grain 1 -spin,
    so their surfaces move together at the contact (no slip, no shear force) while they roll relative to each
    other at 2 spin. The state is held: only the interaction kernel runs, step after step."""
    mat = replace(Material(), rolling_resistance=mu_r)
    sim = Simulation(np.array([[0.0, 0, 0], [2 * R - OVERLAP, 0, 0]]), np.array([R, R]), 2700.0,
                     material_par(mat, damping=0.0))
    sim.rebuild()
    assert sim.nb == 0 and len(sim.ii) == 1
    sim.dt = sim.critical_dt()
    sim.angvel[0] = [0.0, spin, 0.0]
    sim.angvel[1] = [0.0, -spin, 0.0]
    return sim


def _kernel_step(sim):
    """One evaluation of the interaction kernel; returns (force on 0, torque on 0, torque on 1)."""
    particles, inter, _, _ = sim.packed()
    sim.fbuf[:] = 0.0
    laws.interaction_forces_serial(sim.pos, sim.vel, sim.angvel, sim.rad, sim.mass, inter, sim.fbuf, sim.chunks, sim.par, 0,
                                   sim.dt)
    f = sim.fbuf.sum(axis=0)
    return f[0, :3].copy(), f[0, 3:].copy(), f[1, 3:].copy()


def test_rolling_moment_is_the_elastic_plastic_spring():
    mu_r = 0.3
    sim = _rolled_pair(mu_r)
    kn = np.pi * R ** 2 * Material().contact_modulus / (2 * R)
    rr = R / 2
    kr = 2.25 * kn * mu_r ** 2 * rr ** 2
    cap = mu_r * rr * kn * OVERLAP
    step_angle = 2 * 50.0 * sim.dt
    n_elastic = int(cap / (kr * step_angle))
    assert 20 < n_elastic < 5000                 # the spring's range is resolved, and reached in the test
    moments = []
    for _ in range(n_elastic + 200):
        f0, t0, t1 = _kernel_step(sim)
        np.testing.assert_allclose(f0, [-kn * OVERLAP, 0.0, 0.0], rtol=1e-12, atol=1e-12 * kn * OVERLAP)
        np.testing.assert_allclose(t1, -t0, rtol=1e-12, atol=0.0)
        moments.append(t0[1])
    moments = np.array(moments)
    n = np.arange(1, len(moments) + 1)
    # on 0, which rolls +y relative to 1: -k_r x the relative rotation, then the cap
    np.testing.assert_allclose(moments, -np.minimum(kr * step_angle * n, cap), rtol=1e-9)
    assert np.abs(t0[[0, 2]]).max() == 0.0
    # the stored energy holds the rolling spring's, at the cap, beside the normal spring's
    assert sim.strain_energy() == pytest.approx(0.5 * kn * OVERLAP ** 2 + 0.5 * cap ** 2 / kr, rel=1e-9)


def test_rolling_dissipation_is_what_the_spring_gives_up_at_the_cap():
    mu_r = 0.3
    sim = _rolled_pair(mu_r)
    kn = np.pi * R ** 2 * Material().contact_modulus / (2 * R)
    cap = mu_r * (R / 2) * kn * OVERLAP
    step_angle = 2 * 50.0 * sim.dt
    lost = 0.0
    for _ in range(3000):
        particles, inter, _, _ = sim.packed()
        sim.fbuf[:] = 0.0
        lost += laws.interaction_forces_serial(sim.pos, sim.vel, sim.angvel, sim.rad, sim.mass, inter, sim.fbuf, sim.chunks,
                                               sim.par, 0, sim.dt)[2]
    kr = 2.25 * kn * mu_r ** 2 * (R / 2) ** 2
    # at a constant cap the spring gives up what each step's increment puts in above it: the cap x the angle
    # rolled at the cap, plus k_r dtheta^2 / 2 a step
    rolled_at_cap = 3000 * step_angle - cap / kr
    assert cap * rolled_at_cap < lost < cap * rolled_at_cap * (1 + kr * step_angle / cap)
    m, expected = 0.0, 0.0
    for _ in range(3000):
        m += kr * step_angle
        if m > cap:
            expected += 0.5 * (m * m - cap * cap) / kr
            m = cap
    assert lost == pytest.approx(expected, rel=1e-9)


def test_rolling_moment_survives_a_rebuild_and_is_forgotten_on_parting():
    sim = _rolled_pair(0.3)
    for _ in range(50):
        _kernel_step(sim)
    held = sim.mb[0].copy()
    assert np.linalg.norm(held) > 0.0
    sim.rebuild()
    np.testing.assert_array_equal(sim.mb[0], held)
    sim.pos[1, 0] += 2 * OVERLAP                  # apart
    _kernel_step(sim)
    assert not sim.mb[0].any()


def test_no_rolling_resistance_is_free_rolling():
    sim = _rolled_pair(0.0)
    for _ in range(100):
        _, t0, _ = _kernel_step(sim)
    assert not t0.any() and not sim.mb.any()


def test_rolling_resistance_out_of_range_is_refused():
    with pytest.raises(ValueError, match=r"rolling_resistance = 1\.5: expected a number in \[0\.0, 1\.0\]"):
        material_par(replace(Material(), rolling_resistance=1.5), damping=0.7)


def test_energy_account_closes_with_rolling_resistance():
    """A small unbonded heap of grains pressed by a plane: the plane's work = stored + kinetic + damping +
    friction (sliding and rolling), within 1 % (0.29 %; 0.34 % with mu_r = 0, the sliding friction's own
    account; counting the rolling loss as cap x rolled angle gave 1.09 %)."""
    from demcut.packing import PackingSpec, get_packing
    pk = get_packing(PackingSpec(box=(0.006, 0.006, 0.006), mean_radius=0.5e-3, seed=1))
    mat = replace(Material(), rolling_resistance=0.4, friction=0.5)
    # grains shrunk off their packing overlaps, so the plane's work is the only energy that comes in
    sim = Simulation(pk.pos, 0.85 * pk.radius, 2700.0, material_par(mat, damping=0.3))
    sim.planes(np.array([[0.003, 0.003, -0.0005], [0.003, 0.003, 0.0062]]), np.array([[0, 0, 1.0], [0, 0, -1.0]]),
               np.array([[0, 0, 0.0], [0, 0, -0.5]]))
    sim.rebuild()
    sim.dt = sim.critical_dt()
    assert sim.strain_energy() == 0.0
    sim.run(4000)
    e = sim.energy_balance()
    assert e["work"] > 0 and e["friction"] > 0
    spent = e["strain"] + e["kinetic"] + e["damping"] + e["friction"] + e["bond_break"]
    assert abs(e["work"] - spent) < 0.01 * e["work"], e
