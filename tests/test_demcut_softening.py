"""Softening bonds (demcut/mechanisms/softening.py): one bond pulled apart follows the bilinear cohesive law
(peak at sigma_b A, zero force at the rupture opening 2 G_b / sigma_b) and dissipates G_b per unit bond area,
the energy balance closes through the softening, a bond whose ductility is below 1 stays brittle, and a
plane through a packing crosses the bond area that the fracture-energy conversion assumes."""
from dataclasses import replace

import numpy as np
import pytest

from demcut import laws, table5_material
from demcut.engine import Simulation, material_par
from demcut.laws import BROKEN, INTACT, TENSILE
from demcut.mechanisms import softening
from demcut.packing import PackingSpec, get_packing

MAT = replace(table5_material(), bond_modulus=3e9, contact_modulus=3e9)
R = 1e-3
TENSILE_STRENGTH = 1e6


def _pulled_pair(bond_energy, steps=6000, stretch=None):
    """Two bonded 1 mm spheres along x, the first held, the second pulled along x at a constant speed;
    returns (opening, force on the pulled one along -x, the simulation) per step."""
    pos = np.array([[0.0, 0, 0], [2 * R, 0, 0]])
    sim = Simulation(pos, np.array([R, R]), 2700.0, material_par(MAT, damping=0.0))
    sim.bond(pairs=np.array([[0, 1]]), tensile=TENSILE_STRENGTH, cohesion=1e9)
    sim.par[laws.GF] = bond_energy
    sim.dt = sim.critical_dt()
    delta_c = 2 * bond_energy / TENSILE_STRENGTH if bond_energy > 0 else TENSILE_STRENGTH * 2 * R / MAT.bond_modulus
    stretch = stretch or 1.3 * delta_c
    sim.fixmode[:] = 1
    sim.vpresc[1] = [stretch / (steps * sim.dt), 0.0, 0.0]
    opening, force = [], []
    for _ in range(steps):
        sim.run(1)
        opening.append(sim.pos[1, 0] - sim.pos[0, 0] - 2 * R)
        force.append(-sim.force_out[1, 0])
    return np.array(opening), np.array(force), sim


def test_one_bond_follows_the_bilinear_law_and_dissipates_its_fracture_energy():
    area = np.pi * R ** 2
    peak_opening = TENSILE_STRENGTH * 2 * R / MAT.bond_modulus
    bond_energy = 10 * 0.5 * TENSILE_STRENGTH * peak_opening        # ductility mu = 10
    opening, force, sim = _pulled_pair(bond_energy)
    delta_c = 2 * bond_energy / TENSILE_STRENGTH
    # the force is the one of the step's start: one step of opening behind (a 1/6000 of the stretch)
    lag = opening[1] - opening[0]
    expected = np.where(opening - lag <= peak_opening, MAT.bond_modulus / (2 * R) * area * (opening - lag),
                        TENSILE_STRENGTH * area * (delta_c - (opening - lag)) / (delta_c - peak_opening))
    expected = np.clip(expected, 0.0, None)
    # 0.5 % of the peak: the law is exact, the rest is the lag's discretisation at the peak's kink
    np.testing.assert_allclose(force, expected, atol=5e-3 * TENSILE_STRENGTH * area)
    assert sim.kind[0] == BROKEN and sim.crack_type[0] == TENSILE
    work = np.trapezoid(force, opening)
    assert work == pytest.approx(bond_energy * area, rel=0.01)
    # the work the holder did went into softening and breaking: the balance closes
    assert abs(sim.energy_balance()["relative_error"]) < 0.01
    assert sim.acc[4] == pytest.approx(bond_energy * area, rel=0.01)


def test_a_bond_below_ductility_one_is_brittle():
    area = np.pi * R ** 2
    peak_opening = TENSILE_STRENGTH * 2 * R / MAT.bond_modulus
    opening, force, sim = _pulled_pair(0.5 * 0.5 * TENSILE_STRENGTH * peak_opening, stretch=2 * peak_opening)
    brittle_opening, brittle_force, _ = _pulled_pair(0.0, stretch=2 * peak_opening)
    np.testing.assert_array_equal(force, brittle_force)
    assert force.max() == pytest.approx(TENSILE_STRENGTH * area, rel=2e-3) and force[-1] == 0.0


def test_brittle_bonds_store_no_damage():
    _, _, sim = _pulled_pair(0.0)
    assert not sim.damage.any()


def test_bond_area_per_plane_is_what_a_plane_cuts():
    """Count the bond area that three planes through a packing's middle actually cut (each bond whose two
    centres lie on either side), against the formula's sum of A_b L_b / 2 per unit volume: 15 %, the
    packing's anisotropy and its boundary layer."""
    pk = get_packing(PackingSpec(box=(0.012, 0.012, 0.012), mean_radius=0.5e-3, seed=0))
    sim = Simulation(pk.pos, pk.radius, 2700.0, material_par(MAT, damping=0.7))
    sim.bond(gamma=MAT.bond_range, tensile=1e6, cohesion=1e6)
    nb = sim.nb
    i, j = sim.ii[:nb], sim.jj[:nb]
    area_b = np.pi * (MAT.bond_radius_multiplier * np.minimum(sim.rad[i], sim.rad[j])) ** 2
    cut = []
    for c in range(3):
        mid = 0.006
        crossing = (sim.pos[i, c] - mid) * (sim.pos[j, c] - mid) < 0
        cut.append(area_b[crossing].sum() / 0.012 ** 2)
    assert np.mean(cut) == pytest.approx(softening.bond_area_per_plane(sim, pk.porosity), rel=0.15), cut


def test_a_softened_bond_stops_holding_its_grains_below_a_tenth_of_its_peak():
    # one bond pulled on its softening branch: the residual share read back from its damage is the force it
    # carries over its peak force, and the fragment search drops the bond once that share is below
    # HOLDING_SHARE (before the bond breaks, at the rupture opening)
    area = np.pi * R ** 2
    peak_opening = TENSILE_STRENGTH * 2 * R / MAT.bond_modulus
    bond_energy = 10 * 0.5 * TENSILE_STRENGTH * peak_opening        # ductility mu = 10
    delta_c = 2 * bond_energy / TENSILE_STRENGTH
    for target, holds in ((0.5, True), (0.95, False)):
        stretch = peak_opening + target * (delta_c - peak_opening)
        opening, force, sim = _pulled_pair(bond_energy, steps=3000, stretch=stretch)
        assert sim.kind[0] == INTACT
        share = softening.residual_share(sim.damage[:1], np.array([10.0]))[0]
        # the carried force, one step of opening behind (as above)
        assert share == pytest.approx(1 - target, abs=2e-3)
        assert force[-1] / (TENSILE_STRENGTH * area) == pytest.approx(share, abs=5e-3)
        assert bool(softening.holding(sim)[0]) == holds
        assert len(sim.intact_bonds()[0]) == int(holds)
