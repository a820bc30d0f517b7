"""femcut's debris (femcut/debris.py): eroded rock kept as free masses in contact."""
import math

import numpy as np
import pytest

from femcut import IndentationSetup, LinearCutSetup, Material, Pick
from femcut.debris import DEBRIS, DEBRIS_STIFFNESS, debris_contact, node_radius, pairs
from femcut.discretise import discretise
from femcut.mesh import box
from femcut.simulation import Simulation

LAYER_B = dict(density=2750.0, young=3.10e9, poisson=0.22, bts=4.13e6, cohesion=4.70e6, friction_angle_deg=42.52)


def _two(overlap, rest=0.0, v_rel=(0.0, 0.0, 0.0), mu=0.5, dt=1e-7, shear=(0.0, 0.0, 0.0)):
    """Two debris spheres of radius 0.5 mm on the x axis, `overlap` pressed together, one step:
    (forces, rest overlap after, dissipation, the pair's stiffness, tangential displacement after)."""
    r = 0.5e-3
    x_ref = np.array([[0.0, 0, 0], [2 * r - overlap, 0, 0]])
    v = np.array([[0.0, 0, 0], list(v_rel)])
    mass = np.array([2e-6, 3e-6])
    cforce = np.zeros((2, 3))
    rest_arr = np.array([rest])
    s = np.array([list(shear)])
    out = debris_contact(np.array([[0, 1]], np.int64), rest_arr, s, np.array([r, r]), mu, x_ref, np.zeros((2, 3)),
                         v, mass, np.array([DEBRIS, DEBRIS], np.int32), dt, np.array([0, 1], np.int32), cforce)
    return cforce, rest_arr[0], out, DEBRIS_STIFFNESS * mass.min() / dt ** 2, s[0]


def test_a_pressed_pair_pushes_apart_along_the_line_of_centres_and_conserves_momentum():
    f, _, _, k, _ = _two(0.02e-3)
    assert f[1, 0] == pytest.approx(k * 0.02e-3, rel=1e-12) and f[1, 0] > 0
    np.testing.assert_allclose(f[0], -f[1], rtol=0, atol=1e-12 * abs(f[1, 0]))
    np.testing.assert_allclose(f[:, 1:], 0.0)


def test_friction_is_a_tangential_spring_capped_at_coulomb():
    dt = 1e-7
    stick, _, lost, k, sh = _two(0.02e-3, v_rel=(0.0, 1.0, 0.0), dt=dt)   # 0.1 um of slip: the spring holds
    assert -stick[1, 1] == pytest.approx(k * 1.0 * dt, rel=1e-9) and lost == 0.0
    assert sh[1] == pytest.approx(1.0 * dt)
    cap = 0.5 * k * 0.02e-3
    slide, _, lost, _, sh = _two(0.02e-3, v_rel=(0.0, 1.0, 0.0), dt=dt, shear=(0.0, 2e-5, 0.0))
    assert -slide[1, 1] == pytest.approx(cap, rel=1e-9)                   # sliding: mu Fn
    assert sh[1] == pytest.approx(cap / k, rel=1e-9)
    assert lost == pytest.approx(cap * (2e-5 + dt - cap / k), rel=1e-9)  # mu Fn x the slip beyond the cap
    turned, _, _, _, sh = _two(0.02e-3, shear=(1e-6, 0.0, 0.0))            # along the normal: not tangential
    assert np.all(sh == 0.0) and turned[1, 1] == 0.0
    none, _, _, _, _ = _two(0.02e-3, v_rel=(0.0, 1.0, 0.0), mu=0.0)
    assert none[1, 1] == 0.0


def test_a_pair_born_overlapping_starts_unloaded_and_its_rest_overlap_only_shrinks():
    f, rest, _, k, _ = _two(0.05e-3, rest=0.05e-3)          # as born: no force (beyond round-off)
    assert np.all(np.abs(f) < 1e-9 * k * 0.05e-3) and rest == 0.05e-3
    f, rest, _, k, _ = _two(0.08e-3, rest=0.05e-3)          # pressed closer: only the extra pushes
    assert f[1, 0] == pytest.approx(k * 0.03e-3, rel=1e-6) and rest == 0.05e-3
    f, rest, _, _, _ = _two(0.01e-3, rest=0.05e-3)          # moved apart: the rest overlap follows
    assert rest == pytest.approx(0.01e-3) and np.all(f == 0.0)


def test_node_radius_is_half_the_shortest_edge():
    d = discretise(box(np.array([0.0, 1e-3, 3e-3]), np.array([0.0, 2e-3]), np.array([0.0, 2e-3])))
    r = node_radius(d.points, d.conn)
    assert r.min() == pytest.approx(0.5e-3) and r.max() == pytest.approx(1e-3)


def test_pairs_need_a_debris_node_and_keep_their_rest_overlap():
    x = np.array([[0.0, 0, 0], [0.9e-3, 0, 0], [1.8e-3, 0, 0], [5e-3, 0, 0]])
    live = np.array([1, DEBRIS, 1, DEBRIS], np.int32)
    r = np.full(4, 0.5e-3)
    p, rest, shear = pairs(x, live, r, 0.05e-3)
    assert p.tolist() == [[0, 1], [1, 2]]                 # the far debris node touches nothing
    np.testing.assert_allclose(rest, [0.1e-3, 0.1e-3])
    assert np.all(shear == 0.0)
    p2, rest2, shear2 = pairs(x, live, r, 0.05e-3, old=(p[:1], np.array([0.03e-3]), np.array([[0.0, 1e-6, 0.0]])))
    np.testing.assert_allclose(rest2, [0.03e-3, 0.1e-3])
    np.testing.assert_allclose(shear2, [[0.0, 1e-6, 0.0], [0.0, 0.0, 0.0]])
    assert pairs(x, np.array([1, 1, 1, 1], np.int32), r, 1e-3)[0].shape == (0, 2)


def test_pairs_are_every_close_pair_with_a_debris_node():
    """The search from the debris nodes finds the same pairs as brute force: every pair (i < j, one of them
    debris, both in the rock) whose spheres are within the margin, within twice the largest debris radius;
    a debris-debris pair once; dead nodes (0) never."""
    rng = np.random.default_rng(3)
    n = 400
    x = rng.uniform(0.0, 6e-3, size=(n, 3))
    live = rng.choice(np.array([0, 1, DEBRIS], np.int32), size=n, p=[0.1, 0.6, 0.3])
    r = rng.uniform(0.1e-3, 0.4e-3, size=n)
    margin = 0.05e-3
    p, rest, _ = pairs(x, live, r, margin)
    reach = 2.0 * r[live >= DEBRIS].max() + margin
    i, j = np.triu_indices(n, 1)
    dist = np.linalg.norm(x[i] - x[j], axis=1)
    gap = dist - r[i] - r[j]
    one_debris = (live[i] >= DEBRIS) | (live[j] >= DEBRIS)
    want = one_debris & (live[i] > 0) & (live[j] > 0) & (dist <= reach) & (gap < margin)
    assert p.tolist() == np.stack([i[want], j[want]], axis=1).tolist()
    np.testing.assert_allclose(rest, np.maximum(-gap[want], 0.0))
    assert want.sum() > 50


@pytest.mark.parametrize("cls", [IndentationSetup, LinearCutSetup])
@pytest.mark.parametrize("bad", [-0.1, 2.5, math.nan, "0.5", True])
def test_a_bad_debris_friction_is_refused_by_name(cls, bad):
    with pytest.raises(ValueError, match=r"debris_friction = .* must be None .* \[0, 2.0\]"):
        cls(debris_friction=bad)


def _crater(debris_friction):
    """An elastic 8 x 8 x 4 mm block of 1 mm elements whose top 1 mm layer has eroded over the middle
    4 x 4 mm, and a flat-ended pick (a 2 mm worn flat) coming down on the middle. With debris the crater's
    nodes stay as free spheres on the rock below it."""
    d = discretise(box(np.linspace(0, 8e-3, 9), np.linspace(0, 8e-3, 9), np.linspace(-4e-3, 0, 5)))
    sim = Simulation(d, Material.from_lab(**LAYER_B), elastic=True, damping=0.3)
    c = d.points[d.conn].mean(axis=1)
    gone = (c[:, 2] > -1e-3) & (np.abs(c[:, 0] - 4e-3) < 2e-3) & (np.abs(c[:, 1] - 4e-3) < 2e-3)
    sim.alive[gone] = 0
    sim.node_live[:] = np.bincount(d.conn[sim.alive == 1].ravel(), minlength=d.n_nodes)
    sim.set_debris(debris_friction)
    orphans = sim.node_live == 0
    if debris_friction is not None:
        sim.node_live[orphans] = DEBRIS
    base = np.nonzero(d.points[:, 2] < -4e-3 + 1e-9)[0]
    for k in range(3):
        sim.prescribe(base, k)
    sim.group = base
    pick = Pick(tip_angle_deg=80.0, tip_radius=2e-3)
    # the lowest pick point (on a flat of radius 1 mm) starts on the top face over the crater's middle
    sim.set_pick(pick, (4e-3, 4e-3, 2e-3 - 0.2e-3), (0, 0, 1), (0, 0, -1.0), flat=-2e-3 + 0.2e-3)
    return sim, orphans


def test_debris_in_a_crater_carries_the_pick_to_the_rock_below():
    """Pushed 0.8 mm into a 1 mm deep crater, the pick touches only the crater's nodes: without debris it
    meets nothing; with it, its force passes through the debris into the block and comes out at the base."""
    out = {}
    for mu in (None, 0.5):
        sim, orphans = _crater(mu)
        assert orphans.sum() == 9                      # the crater's top-face nodes, 3 x 3
        fz, rz = [], []
        for _ in range(18):                            # dt 0.436 us: 0.785 mm at 1 m/s
            rows = sim.run_chunk(100, 100)
            fz.append(rows[-1, 2 + 2])
            rz.append(rows[-1, 5 + 2])
        out[mu] = (np.array(fz), np.array(rz), sim)
    fz_off, _, _ = out[None]
    assert np.all(fz_off == 0.0)
    fz_on, rz_on, sim = out[0.5]
    assert fz_on[-1] > 500.0                           # N; 1.5 kN at 0.87 mm when this test was written
    assert rz_on[-1] == pytest.approx(fz_on[-1], rel=0.05)  # quasi-static: the base takes what the pick gives
    assert np.all(sim.node_live[orphans] == DEBRIS)


def test_the_kernel_keeps_the_nodes_of_eroded_rock_as_debris():
    """A pick pressed into a block whose elements erode at 0.2 % strain: without debris the nodes left with no
    live element drop out (node_live 0); with it the explicit kernel marks each of them DEBRIS, and none drops."""
    import dataclasses
    d = discretise(box(np.linspace(0, 8e-3, 9), np.linspace(0, 8e-3, 9), np.linspace(-4e-3, 0, 5)))
    rock = dataclasses.replace(Material.from_lab(**LAYER_B), strain_limit=0.002)
    used = np.zeros(d.n_nodes, bool)
    used[d.conn.ravel()] = True
    out = {}
    for mu in (None, 0.5):
        sim = Simulation(d, rock, damping=0.3)
        base = np.nonzero(d.points[:, 2] < -4e-3 + 1e-9)[0]
        for k in range(3):
            sim.prescribe(base, k)
        sim.set_debris(mu)
        sim.set_pick(Pick(), (4e-3, 4e-3, 0.5e-3), (0, 0, 1), (0, 0, -1.0))   # the tip sphere on the top face
        for _ in range(15):
            sim.run_chunk(100, 100)
        out[mu] = sim
    off, on = out[None], out[0.5]
    assert (off.alive == 0).sum() > 0 and np.any((off.node_live == 0) & used)
    assert not np.any(off.node_live == DEBRIS)
    assert np.any(on.node_live == DEBRIS) and not np.any((on.node_live == 0) & used)
    # a debris node is exactly a node all of whose elements are gone
    gone = np.bincount(d.conn[on.alive == 1].ravel(), minlength=d.n_nodes) == 0
    np.testing.assert_array_equal(on.node_live == DEBRIS, gone & used)
