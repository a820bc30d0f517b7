"""Flat-joint bonds (demcut/mechanisms/flat_joint.py): intact and elastic, a flat joint gives the parallel bond's
forces and moments; pulled apart it peaks at sigma_b times its bonded area; bent, it breaks on its stretched side
first and keeps carrying a moment on its pressed side (where a parallel bond breaks whole); its energy account
closes; slits are drawn per interface from the seed and start as broken bonds without a crack; a broken interface
keeps pressing, resists rolling and slips at its friction; a bad bond law or slit fraction is refused by name."""
from dataclasses import replace

import numpy as np
import pytest

from demcut import Material, laws
from demcut.engine import Simulation, material_par
from demcut.laws import BROKEN, INTACT, TENSILE
from demcut.mechanisms import flat_joint
from demcut.packing import PackingSpec, get_packing

R = 1e-3
STRONG = 1e12
MAT = replace(Material(), bond_modulus=3e9, contact_modulus=3e9)
FLAT = replace(MAT, bond_law="flat_joint")


def _pair(mat, direction=(1.0, 0.0, 0.0), tensile=STRONG, cohesion=STRONG):
    n = np.asarray(direction, float) / np.linalg.norm(direction)
    sim = Simulation(np.array([[0.0, 0, 0], 2 * R * n]), np.array([R, R]), 2700.0, material_par(mat, damping=0.0))
    sim.bond(pairs=np.array([[0, 1]]), tensile=tensile, cohesion=cohesion)
    sim.dt = sim.critical_dt()
    return sim


def _kernel_step(sim):
    """One evaluation of the interaction kernel, then the particles move by their (held) velocities;
    returns the forces and torques on both particles (2, 6)."""
    _, inter, _, _ = sim.packed()
    sim.fbuf[:] = 0.0
    laws.interaction_forces_serial(sim.pos, sim.vel, sim.angvel, sim.rad, sim.mass, inter, sim.fbuf, sim.chunks,
                                   sim.par, 0, sim.dt)
    sim.pos += sim.vel * sim.dt
    return sim.fbuf.sum(axis=0)[:2].copy()


def test_an_intact_flat_joint_is_the_parallel_bond_elastically():
    rng = np.random.default_rng(3)
    direction = rng.normal(size=3)
    sims = [_pair(MAT, direction), _pair(FLAT, direction)]
    vel = rng.normal(size=(2, 3)) * 1e-3
    angvel = rng.normal(size=(2, 3)) * 2.0
    for sim in sims:
        sim.vel[:] = vel; sim.angvel[:] = angvel
    scale = None
    for _ in range(300):
        parallel, flat = (_kernel_step(s) for s in sims)
        scale = np.abs(parallel).max(axis=0)
        # the same bending stiffness k_n I from four elements at R_b / sqrt(2): equal to round-off
        np.testing.assert_allclose(flat, parallel, rtol=0, atol=1e-9 * scale.max())
    assert scale[3:].max() > 0 and scale[:3].max() > 0       # the pair was bent, twisted, sheared and stretched
    assert sims[1].kind[0] == INTACT and flat_joint.bonded_share(sims[1]) == 1.0


def _pulled(mat, bonded=None, steps=3000):
    sim = _pair(mat, tensile=1e6)
    if bonded is not None:
        sim.flat_bonded[0] = bonded
    peak = 1e6 * 2 * R / mat.bond_modulus       # the opening at which sigma_b is reached
    sim.fixmode[:] = 1
    sim.vpresc[1] = [2 * peak / (steps * sim.dt), 0.0, 0.0]
    force = []
    for _ in range(steps):
        sim.run(1)
        force.append(-sim.force_out[1, 0])
    return np.array(force), sim


@pytest.mark.parametrize("bonded", [(1, 1, 1, 1), (1, 0, 1, 0), (0, 0, 0, 1)])
def test_pulled_apart_it_peaks_at_sigma_b_times_its_bonded_area(bonded):
    force, sim = _pulled(FLAT, np.array(bonded, np.int8))
    area = np.pi * R ** 2
    # one step's opening of lag: 1/1500 of the peak opening
    assert force.max() == pytest.approx(1e6 * area * sum(bonded) / 4, rel=2e-3)
    assert sim.kind[0] == BROKEN and sim.crack_type[0] == TENSILE and force[-1] == 0.0
    assert abs(sim.energy_balance()["relative_error"]) < 1e-3


def _bent(mat, steps=4000, turn=0.02):
    """Grain 1 turned about y (the pair along x) at a constant rate, grain 0 held, no other motion:
    returns (the moment on 0 about y, per step) and the simulation."""
    sim = _pair(mat, tensile=1e6, cohesion=1e9)
    moment = []
    for _ in range(steps):
        sim.angvel[1] = [0.0, turn / (steps * sim.dt), 0.0]
        moment.append(_kernel_step(sim)[0, 4])
    return np.array(moment), sim


def test_bent_it_breaks_on_its_stretched_side_first_and_keeps_a_moment():
    parallel, sp = _bent(MAT)
    flat, sf = _bent(FLAT)
    assert sp.kind[0] == BROKEN and sp.crack_type[0] == TENSILE
    # the parallel bond's moment drops to a contact's (none: the grains touch without overlap)
    assert abs(parallel[-1]) < 1e-6 * np.abs(parallel).max()
    assert sf.kind[0] == INTACT
    assert 0 < flat_joint.bonded_share(sf) < 1          # the stretched side has broken, the pressed side not
    # past the parallel bond's break the flat joint keeps turning its moment up on its pressed elements
    after = np.argmax(np.abs(parallel) < 1e-6 * np.abs(parallel).max())
    assert abs(flat[-1]) > abs(flat[after - 1])


def test_a_pressed_disc_fails_in_shear_at_its_cohesion_and_bond_friction():
    """All four elements bonded and pressed by delta, then slid sideways: the disc holds c_b A + N tan phi_b (the
    bonded elements' Coulomb criterion; the grain friction acts only on unbonded elements), then slips at mu N."""
    cohesion = 1e4
    sim = _pair(FLAT, cohesion=cohesion)
    delta = 1e-5
    sim.pos[1, 0] -= delta
    knb_area = FLAT.bond_modulus / (2 * R) * np.pi * R ** 2
    sim.vel[1] = [0.0, 0.0, 1e-3]
    shear, normal = [], []
    for _ in range(20000):
        n = (sim.pos[1] - sim.pos[0]) / np.linalg.norm(sim.pos[1] - sim.pos[0])
        force = _kernel_step(sim)[0, :3]                 # on grain 0, split along the pair's normal at the step
        normal.append(-force @ n)
        shear.append(np.linalg.norm(force - (force @ n) * n))
        if sim.kind[0] == BROKEN and len(shear) > 10 and shear[-1] < shear[-2]:
            break
    assert sim.kind[0] == BROKEN and sim.crack_type[0] == laws.SHEAR
    peak = int(np.argmax(shear))
    n_at_peak = normal[peak]
    assert n_at_peak == pytest.approx(knb_area * delta, rel=0.01)
    tan_phi = np.tan(np.radians(FLAT.bond_friction_angle_deg))
    assert shear[peak] == pytest.approx(cohesion * np.pi * R ** 2 + n_at_peak * tan_phi, rel=0.01)
    assert shear[-1] == pytest.approx(FLAT.friction * normal[-1], rel=0.01)


def test_a_broken_interface_keeps_pressing_resists_rolling_and_slips_at_its_friction():
    """A slit interface (no element bonded) between two grains pressed together by delta and rolled about y:
    the element on the opened side carries nothing, the opposite one ke (delta + b), and the moment on grain 0
    is rho times that force (an ordinary contact has none). Then slid sideways, its shear force stops at mu
    times its compression."""
    sim = _pair(FLAT)
    sim.flat_bonded[0] = 0
    sim.kind[0] = BROKEN
    delta = 1e-7
    sim.pos[1, 0] -= delta
    rb = R                                           # lambda = 1
    rho = rb / np.sqrt(2)
    ke = FLAT.bond_modulus / (2 * R) * np.pi * rb ** 2 / 4
    steps = 2000
    turn = 3 * delta / rho                           # the opened side's opening reaches 2 delta
    # the two grains turned opposite ways, so that their surfaces do not slip at the contact point
    sim.angvel[1] = [0.0, 0.5 * turn / (steps * sim.dt), 0.0]
    sim.angvel[0] = -sim.angvel[1]
    for _ in range(steps + 1):
        out = _kernel_step(sim)
    b = rho * turn * (steps + 1) / steps
    pressed = ke * (delta + b)
    assert abs(out[0, 4]) == pytest.approx(rho * pressed, rel=1e-6)
    assert -out[0, 0] == pytest.approx(pressed + 2 * ke * delta, rel=1e-6)     # the two side elements keep delta
    assert sim.kind[0] == BROKEN and sim.flat_bonded[0, 0] == 0                  # still an interface
    sim.angvel[:] = 0.0
    sim.vel[1] = [0.0, 0.0, 1e-4]
    shear = []
    for _ in range(3000):
        out = _kernel_step(sim)
        shear.append(np.hypot(out[0, 1], out[0, 2]))
    compression = -out[0, 0]
    assert max(shear) == pytest.approx(FLAT.friction * compression, rel=1e-3)


def test_its_energy_account_closes_in_a_crushed_packing():
    """A small packing squeezed between two walls until its bonds break: the work done equals what is stored,
    damped, rubbed and released by breaking elements within 2 %."""
    pk = get_packing(PackingSpec(box=(0.006, 0.006, 0.008), mean_radius=0.4e-3, seed=1))
    mat = replace(FLAT, bond_tensile_strength=2e6, bond_cohesion=6e6, slit_fraction=0.25)
    sim = Simulation(pk.pos, pk.radius, mat.density, material_par(mat, damping=0.2))
    sim.bond(gamma=1.2, tensile=mat.bond_tensile_strength, cohesion=mat.bond_cohesion,
             rng=np.random.default_rng(0), slit_fraction=mat.slit_fraction)
    sim.dt = sim.critical_dt()
    z = sim.pos[:, 2]
    top = z > z.max() - 0.8e-3
    bottom = z < z.min() + 0.8e-3
    sim.fixmode[top | bottom] = 1
    sim.vpresc[top] = [0.0, 0.0, -0.2]
    sim.run(3000)
    assert sim.acc[5] + sim.acc[6] > 10                 # bonds broke
    assert abs(sim.energy_balance()["relative_error"]) < 0.02


def test_slits_are_drawn_per_interface_from_the_seed_and_start_as_broken_bonds_without_a_crack():
    pk = get_packing(PackingSpec(box=(0.008, 0.008, 0.008), mean_radius=0.4e-3, seed=0))

    def bonded(fraction, seed):
        mat = replace(FLAT, slit_fraction=fraction)
        sim = Simulation(pk.pos, pk.radius, mat.density, material_par(mat, damping=0.0))
        sim.bond(gamma=1.2, tensile=1e6, cohesion=1e6, rng=np.random.default_rng(seed), slit_fraction=fraction)
        return sim
    full, half, again = bonded(0.0, 0), bonded(0.3, 0), bonded(0.3, 0)
    assert (full.flat_bonded == 1).all() and len(full.flat_frame) == full.nb and (full.kind[:full.nb] == INTACT).all()
    assert half.nb == full.nb
    intact = half.kind[:half.nb] == INTACT
    assert 1 - intact.mean() == pytest.approx(0.3, abs=0.02)
    assert (half.flat_bonded[~intact] == 0).all() and (half.flat_bonded[intact] == 1).all()
    assert len(half.cracks()[0]) == 0
    np.testing.assert_array_equal(half.flat_bonded, again.flat_bonded)      # the seed sets the draw
    # each frame vector is a unit vector in its bond's plane
    n = half.pos[half.jj[:half.nb]] - half.pos[half.ii[:half.nb]]
    n /= np.linalg.norm(n, axis=1)[:, None]
    e1 = half.flat_frame[:, :3]
    np.testing.assert_allclose(np.linalg.norm(e1, axis=1), 1.0, atol=1e-12)
    assert np.abs((e1 * n).sum(axis=1)).max() < 1e-12


@pytest.mark.parametrize("change, field", [
    (dict(bond_law="flat"), "Material.bond_law"),
    (dict(bond_law="flat_joint", slit_fraction=0.95), "slit_fraction"),
    (dict(slit_fraction=0.2), "Material.slit_fraction"),
    (dict(bond_law="flat_joint", moment_contribution=0.5), "Material.moment_contribution"),
    (dict(bond_law="flat_joint", fracture_energy=10.0), "Material.fracture_energy"),
])
def test_a_bad_bond_law_or_slit_fraction_is_refused_by_name(change, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        material_par(replace(MAT, **change), damping=0.0)
