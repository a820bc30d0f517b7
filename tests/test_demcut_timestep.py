"""demcut's time step (timestep.py): Gershgorin's bound lies below the exact stable step and not far below
it, and the exact step is the kernel's: an undamped elastic cluster just below it keeps its energy, just
above it blows up (so the stiffness matrix that the bound and the exact step read is the one the kernel
integrates)."""
import numpy as np
import pytest

from demcut.engine import Simulation, material_par
from demcut.params import Material
from demcut.timestep import DT_SAFETY, _row_sums, critical_dt, exact_critical_dt, scaled_stiffness


def _cluster(seed=3):
    rng = np.random.default_rng(seed)
    grid = np.array([[i, j, k] for i in range(4) for j in range(4) for k in range(3)], float)
    rad = rng.uniform(0.4e-3, 0.6e-3, len(grid))
    pos = grid * 1.0e-3 + rng.normal(0.0, 0.04e-3, grid.shape)
    sim = Simulation(pos, rad, 2700.0, material_par(Material(), damping=0.0, elastic=True))
    sim.bond(gamma=1.2, tensile=1e9, cohesion=1e9)
    return sim


def test_bound_is_below_the_exact_step_and_within_2x_of_it():
    sim = _cluster()
    bound, exact = critical_dt(sim, 1.0), exact_critical_dt(sim)
    assert 0.5 * exact < bound < exact, (bound, exact)
    assert critical_dt(sim) == pytest.approx(DT_SAFETY * bound)


@pytest.mark.parametrize("fraction, stable", [(0.97, True), (1.05, False)])
def test_the_exact_step_is_the_kernels_stability_limit(fraction, stable):
    sim = _cluster()
    sim.dt = fraction * exact_critical_dt(sim)
    rng = np.random.default_rng(1)
    sim.vel[:] = rng.normal(0.0, 1e-3, sim.vel.shape)
    sim.angvel[:] = rng.normal(0.0, 1.0, sim.angvel.shape)
    sim.run(1)
    e0 = sim.strain_energy() + sim.acc[7]
    sim.run(4000)
    e1 = sim.strain_energy() + sim.acc[7]
    grown = e1 / e0
    # leapfrog's energy only oscillates below the limit (a few % here); above it the top mode grows each step
    assert (grown < 1.2) == stable, grown


def test_the_bounds_row_sums_are_those_of_the_assembled_matrix():
    """The bound's one-pass row sums (numba) against the absolute row sums of the matrix scipy assembles from the
    same laws. For one bond the two agree to round-off (a lever arm or a coupling left out of either shows here,
    though the bound alone might still lie below the exact step). For a cluster the one-pass sums, which add the
    bonds' absolute values, bound the assembled ones from above."""
    def rows_of(sim):
        nb = sim.nb
        return _row_sums(sim.pos, sim.rad, sim.mass, sim.inertia, np.ones(sim.n, bool), sim.ii[:nb].astype(np.int64),
                         sim.jj[:nb].astype(np.int64), nb, int(sim.par[0]), sim.par[1], sim.par[2], sim.par[4],
                         sim.par[5], 0.0)
    pair = Simulation(np.array([[0.0, 0, 0], [0.8e-3, 0.5e-3, 0.3e-3]]), np.array([0.5e-3, 0.45e-3]), 2700.0,
                      material_par(Material(), damping=0.0, elastic=True))
    pair.bond(gamma=1.2, tensile=1e9, cohesion=1e9)
    assert pair.nb == 1
    np.testing.assert_allclose(rows_of(pair), np.abs(scaled_stiffness(pair)).sum(axis=1).A1, rtol=1e-10)
    sim = _cluster()
    assert np.all(rows_of(sim) >= np.abs(scaled_stiffness(sim)).sum(axis=1).A1 * (1 - 1e-12))
