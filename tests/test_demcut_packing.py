"""Packing: deterministic from its seed, dense, the stated radius spread, cached."""
import numpy as np

from demcut.packing import PackingSpec, get_packing, _generate, overlap_stats


def test_packing_deterministic_dense_and_polydisperse(tmp_path, monkeypatch):
    monkeypatch.setenv("DEMCUT_CACHE", str(tmp_path))
    spec = PackingSpec(box=(0.012, 0.012, 0.012), mean_radius=1e-3, seed=3)
    a = _generate(spec)
    b = _generate(spec)
    assert np.array_equal(a.pos, b.pos)
    # random dense packing of spheres in a walled box: porosity 0.36-0.42
    assert 0.36 < a.porosity < 0.42
    assert 1.55 < a.radius.max() / a.radius.min() <= 1.66 + 1e-9
    mean_ov, max_ov, coord = overlap_stats(a.pos, a.radius)
    assert mean_ov < 0.03           # relaxed: mean overlap below 3 % of the pair's radius sum
    assert 4.5 < coord < 8
    c = get_packing(spec)            # written to and then read from the cache
    d = get_packing(spec)
    assert np.array_equal(c.pos, d.pos) and list(tmp_path.glob("pack_*.npz"))


def test_graded_packing_is_finer_in_the_zone():
    spec = PackingSpec(box=(0.03, 0.02, 0.01), mean_radius=1e-3, seed=1, zone_lo=(0, 0.007, 0.005),
                       zone_hi=(0.03, 0.013, 0.01), grade_factor=2.0, grade_length=4e-3)
    p = _generate(spec)
    inz = (p.pos[:, 1] > 0.007) & (p.pos[:, 1] < 0.013) & (p.pos[:, 2] > 0.005)
    far = (p.pos[:, 1] < 0.002) & (p.pos[:, 2] < 0.003)
    assert p.radius[far].mean() > 1.5 * p.radius[inz].mean()


def test_neighbour_search_finds_every_pair_of_a_graded_packing():
    # find_pairs sizes its cells for the median particle and lets each pair be found by its larger
    # particle; a brute-force distance check over all pairs is the reference, for contacts (reach 1 with a
    # skin) and for bonding (reach 1.2, no skin), on a packing whose radii span a factor of 4 x 1.66
    from demcut.neighbors import find_pairs
    spec = PackingSpec(box=(0.02, 0.014, 0.01), mean_radius=0.5e-3, seed=2, zone_lo=(0, 0.005, 0.006),
                       zone_hi=(0.02, 0.009, 0.01), grade_factor=4.0, grade_length=4e-3)
    p = _generate(spec)
    assert p.radius.max() / p.radius.min() > 4.0
    d = np.linalg.norm(p.pos[:, None, :] - p.pos[None, :, :], axis=2)
    rsum = p.radius[:, None] + p.radius[None, :]
    for reach, skin in ((1.0, 0.3 * p.radius.min()), (1.2, 0.0)):
        i, j = find_pairs(p.pos, p.radius, reach, skin)
        assert np.all(i < j)
        want = np.argwhere(np.triu(d < reach * rsum + skin, k=1))
        assert set(zip(i.tolist(), j.tolist())) == set(map(tuple, want.tolist()))
        assert len(i) == len(want)  # and none twice


def test_neighbour_search_finds_pairs_among_debris_thrown_far_from_the_block():
    # debris far outside the block goes into the edge cells of a grid window around the block: pairs among
    # the debris (on every side, and beyond two faces at once) and between debris and the block must all be
    # found. The brute-force distance check is the reference.
    from demcut.neighbors import find_pairs
    p = _generate(PackingSpec(box=(0.01, 0.01, 0.01), mean_radius=0.5e-3, seed=3))
    r = p.radius.mean()
    rng = np.random.default_rng(0)
    debris = []
    for centre in ((0.5, 0.005, 0.005), (-0.4, 0.005, 0.005), (0.005, 0.3, -0.2), (0.3, -0.3, 0.6),
                   (0.0105 + r, 0.005, 0.005)):
        c = np.array(centre)
        debris += [c, c + rng.normal(0, 0.2 * r, 3) + [1.9 * r, 0, 0], c + [0, 0, 2.05 * r]]
    pos = np.vstack([p.pos, debris])
    rad = np.concatenate([p.radius, np.full(len(debris), r)])
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
    rsum = rad[:, None] + rad[None, :]
    skin = 0.3 * rad.min()
    i, j = find_pairs(pos, rad, 1.0, skin)
    want = np.argwhere(np.triu(d < rsum + skin, k=1))
    assert set(zip(i.tolist(), j.tolist())) == set(map(tuple, want.tolist()))
    assert len(i) == len(want)
    assert np.sum(j >= p.n) >= 6                     # the test has debris pairs to find
