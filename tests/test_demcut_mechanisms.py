"""demcut mechanisms (docs/mechanisms.md), CI-fast: the contract's fields, validation, each mechanism's
physics at the smallest size that shows it, checkpoints bound to mechanisms, and the two defects (raw
cut volume; the indentation's min_chip_volume / drop_fraction). The coarse verification runs are in
test_demcut_mechanisms_slow.py. Each tolerance says why it is what it is."""
import dataclasses
import math
from dataclasses import replace

import numpy as np
import pytest

import demcut
from demcut import (MECHANISMS, Confinement, IndentationSetup, Joints, LinearCutSetup, Moisture, Pick, Rate,
                    Wear, run_indentation, run_linear_cut, table5_material, virtual_test)
from demcut.engine import Simulation, material_par
from demcut.laws import BROKEN, JOINT, INTACT
from demcut.walls import cone_distance, pick_distance
from demcut.mechanisms.wear import flat_geometry

MAT = table5_material()

# the contract (docs/mechanisms.md): fields without defaults, then (name, default)
CONTRACT = {
    "confinement": ["confining_stress"],
    "moisture": ["softening_coefficient", "saturation", ("exponent", 1.0)],
    "joints": ["spacing", ("dip_deg", 90.0), ("strike_deg", 0.0), ("friction_angle_deg", 30.0), ("seed", 0)],
    "wear": ["tip_radius", ("flat_diameter", 0.0)],
    "rate": ["loading_rate", "reference_rate", ("sensitivity", 0.05)],
}


def test_contract_fields_order_and_defaults():
    assert list(MECHANISMS) == ["confinement", "moisture", "joints", "wear", "rate"]
    assert demcut.virtual_test is virtual_test
    for name, spec in CONTRACT.items():
        cls = MECHANISMS[name]
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
        fields = dataclasses.fields(cls)
        for f, want in zip(fields, spec):
            if isinstance(want, tuple):
                assert (f.name, f.default) == want, (name, f.name)
            else:
                assert f.name == want and f.default is dataclasses.MISSING, (name, f.name)
        # the solver's own fields come after the contract's, all with defaults
        for f in fields[len(spec):]:
            assert f.default is not dataclasses.MISSING, (name, f.name)


@pytest.mark.parametrize("make, field, value", [
    (lambda: Confinement(-1e6), "confining_stress", "-1000000.0"),
    (lambda: Moisture(1.5, 1.0), "softening_coefficient", "1.5"),
    (lambda: Moisture(0.77, 1.2), "saturation", "1.2"),
    (lambda: Moisture(0.77, 1.0, exponent=4.0), "exponent", "4.0"),
    (lambda: Joints(0.0), "spacing", "0.0"),
    (lambda: Joints(0.01, dip_deg=95.0), "dip_deg", "95.0"),
    (lambda: Joints(0.01, friction_angle_deg=70.0), "friction_angle_deg", "70.0"),
    (lambda: Wear(0.0), "tip_radius", "0.0"),
    (lambda: Wear(1e-3, flat_diameter=0.02), "flat_diameter", "0.02"),
    (lambda: Rate(1e-5, 1e-5, sensitivity=0.5), "sensitivity", "0.5"),
])
def test_validation_names_field_value_and_range(make, field, value):
    with pytest.raises(ValueError) as e:
        make()
    msg = str(e.value)
    assert field in msg and value in msg and ("[" in msg or "(" in msg), msg


def test_rate_factor_must_stay_positive_and_one_of_each_kind():
    with pytest.raises(ValueError, match="must be > 0"):
        Rate(1e-12, 1e-5, sensitivity=0.3)          # 1 + 0.3 * (-7) < 0
    with pytest.raises(ValueError, match="at most one"):
        run_linear_cut(MAT, Pick(), LinearCutSetup(travel=1e-4), mechanisms=(Moisture(0.8, 1.0), Moisture(0.7, 1.0)))


def test_unit_factor_mechanisms_change_nothing_to_the_bit():
    # moisture with s = 0 (dry: factor 1), rate at the reference rate (factor 1), and wear with the pick's
    # own radius and no flat are the reference model, so the run must equal the run without them exactly
    st = LinearCutSetup(resolution=2e-3, travel=2e-3, record_every=500)
    a = run_linear_cut(MAT, Pick(), st)
    b = run_linear_cut(MAT, Pick(), st, mechanisms=(Moisture(0.77, 0.0), Rate(1e-5, 1e-5),
                                                    Wear(Pick().tip_radius)))
    for f in ("force_cutting", "force_normal", "force_side", "cut_volume", "cracks_tensile"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_strength_factors_scale_bond_strengths_only():
    m = Moisture(0.77, 1.0).apply_material(MAT)
    assert m.bond_tensile_strength == pytest.approx(0.77 * MAT.bond_tensile_strength, rel=1e-12)
    assert m.bond_cohesion == pytest.approx(0.77 * MAT.bond_cohesion, rel=1e-12)
    assert (m.bond_modulus, m.contact_modulus, m.friction) == (MAT.bond_modulus, MAT.contact_modulus, MAT.friction)
    assert Moisture(0.64, 0.5).strength_factor == pytest.approx(0.8, rel=1e-12)      # K_R^(theta s)
    assert Rate(1e-3, 1e-5, sensitivity=0.05).strength_factor == pytest.approx(1.10, rel=1e-12)


def test_moisture_smoke_ucs_ratio():
    # UCS is homogeneous of degree 1 in (sigma_b, c_b) at fixed geometry, so saturated/dry = K_R; 5 %
    # (the contract's) covers the discrete failure sequence of a ~500-particle smoke prism
    dry = virtual_test(MAT, "ucs", resolution=2e-3, fidelity="smoke")
    wet = virtual_test(MAT, "ucs", mechanisms=(Moisture(0.77, 1.0),), resolution=2e-3, fidelity="smoke")
    assert abs(wet.peak / dry.peak / 0.77 - 1) < 0.05, (wet.peak, dry.peak)
    assert dry.confining_stress == 0.0 and math.isfinite(dry.young) and dry.info["kind"] == "ucs"


def test_confinement_pressure_adds_up_to_p_times_face_area():
    # ray-cast exposed areas: each face's forces add up to p x the covered projected area, which for a
    # dense packing is its bounding face within 1 % (a few uncovered corner cells)
    from demcut.packing import PackingSpec, get_packing
    pk = get_packing(PackingSpec(box=(0.016, 0.016, 0.032), mean_radius=1e-3, seed=0))
    p = 2e6
    f = Confinement(p).face_forces(pk.pos, pk.radius, np.ones(pk.n, bool))
    lo = (pk.pos - pk.radius[:, None]).min(0); hi = (pk.pos + pk.radius[:, None]).max(0)
    ext = hi - lo
    for ax, (u, w) in ((0, (1, 2)), (1, (0, 2))):
        push_in = f[:, ax] < 0            # particles on the +ax face are pushed towards -ax
        area = ext[u] * ext[w]
        assert abs(-f[push_in, ax].sum() / (p * area) - 1) < 0.01
        assert abs(f[f[:, ax] > 0, ax].sum() / (p * area) - 1) < 0.01
    assert np.all(f[:, 2] == 0.0)
    # the load sits on the outer particles: rays that pass through surface pores reach a few deeper
    # ones, which carry little (3.8 % here deeper than one largest diameter; bound 10 %)
    sel = f[:, 0] < 0
    depth = hi[0] - (pk.pos[sel, 0] + pk.radius[sel])
    deep = depth > 2 * pk.radius.max()
    assert f[sel, 0][deep].sum() / f[sel, 0].sum() < 0.10


def test_confinement_loads_the_block_not_the_debris():
    # a grain that has lost its bonds and flown past the +x face, above the top: without the base mask it is
    # the outermost grain on its rays and takes the pressure; with it (the cutting runs) only the block does
    from demcut.packing import PackingSpec, get_packing
    from demcut.virtual_tests import _bonded
    pk = get_packing(PackingSpec(box=(0.016, 0.016, 0.016), mean_radius=1e-3, seed=0))
    sim = _bonded(MAT, pk.pos, pk.radius, 0.7, False, 0)
    base = sim.pos[:, 2] - sim.rad < 0.3 * sim.rad
    top = int(np.argmax(sim.pos[:, 2]))
    mine = (sim.ii[:sim.nb] == top) | (sim.jj[:sim.nb] == top)
    sim.kind[:sim.nb][mine] = BROKEN
    sim.pos[top] = [sim.pos[:, 0].max() + 5e-3, 0.008, sim.pos[top, 2] + 3e-3]
    conf = Confinement(2e6)
    conf.update(sim, ~base)
    assert sim.fixmode[top] == 3 and sim.vpresc[top, 0] < 0
    conf.update(sim, ~base, base=base)
    assert sim.fixmode[top] == 0 and not sim.vpresc[top].any()
    assert (sim.fixmode[~base] == 3).sum() > 20


def test_triaxial_smoke_sigma1_grows_with_sigma3():
    # the fast version of the coarse triaxial: sigma1 at 5 MPa above the UCS by more than the confining
    # stress itself (any frictional material: k > 1)
    u = virtual_test(MAT, "ucs", resolution=2e-3, fidelity="smoke")
    t = virtual_test(MAT, "triaxial", confining_stress=5e6, resolution=2e-3, fidelity="smoke")
    assert t.confining_stress == 5e6 and t.info["hydrostatic_steps"] > 0
    assert t.peak > u.peak + 5e6, (u.peak, t.peak)
    with pytest.raises(ValueError, match="triaxial"):
        virtual_test(MAT, "ucs", confining_stress=1e6, resolution=2e-3, fidelity="smoke")


def test_joint_geometry_and_offset_from_seed():
    j = Joints(0.01, dip_deg=30.0, strike_deg=40.0, seed=5)
    d, s = math.radians(30), math.radians(40)
    np.testing.assert_allclose(j.normal, [math.sin(d) * math.cos(s), -math.sin(d) * math.sin(s), math.cos(d)])
    assert j.plane_offset == np.random.default_rng(5).uniform(0, 0.01)
    assert Joints(0.01, offset=0.004).plane_offset == 0.004
    x = np.array([[0.0, 0, 0], [0.0041, 0, 0], [0.0139, 0, 0], [0.0141, 0, 0]]) @ np.eye(3)
    np.testing.assert_array_equal(Joints(0.01, offset=0.004).slab(x), [-1, 0, 0, 1])


def _pair_sim(joint, mu=0.2, mu_j=math.tan(math.radians(30))):
    """Two bonded 1 mm spheres side by side (x), the pair turned into a joint contact or a broken bond."""
    pos = np.array([[0.0, 0, 0], [1.99e-3, 0, 0]])
    sim = Simulation(pos, np.array([1e-3, 1e-3]), 2700.0, material_par(replace(MAT, friction=mu), damping=0.7))
    sim.bond(pairs=np.array([[0, 1]]), tensile=1e6, cohesion=1e6)
    if joint:
        Joints(1.0, friction_angle_deg=math.degrees(math.atan(mu_j)), offset=1e-3).apply(sim)
    else:
        sim.kind[:] = BROKEN
    sim.rebuild()
    sim.dt = sim.critical_dt()
    return sim


@pytest.mark.parametrize("joint", [True, False])
def test_joint_contact_slides_at_the_joint_friction(joint):
    # particle 0 held, particle 1 pressed into it (overlap 1e-5 m) and dragged along z at a prescribed
    # speed (no rotation): once sliding, shear / normal force = the pair's friction coefficient, tan 30
    # = 0.577 for a joint contact, the particles' 0.2 for an ordinary broken bond, in the contact's
    # frame: the joint's normal (x) for the smooth joint, the line of centres (tilted by the slid
    # distance / 2 mm) for the sphere contact. 1 %: round-off and the one-step lag of the stored normal
    sim = _pair_sim(joint)
    assert (sim.crack_type[0] == JOINT) == joint and sim.kind[0] == BROKEN
    sim.pos[1, 0] -= 1e-5
    sim.fixmode[:] = 1
    sim.vpresc[1] = [0.0, 0.0, 5e-5 / (4000 * sim.dt)]
    sim.run(4000)
    f = sim.force_out[1]
    n = np.array([1.0, 0, 0]) if joint else (sim.pos[1] - sim.pos[0]) / np.linalg.norm(sim.pos[1] - sim.pos[0])
    fn = f @ n
    ft = np.linalg.norm(f - fn * n)
    mu = 0.5773502691896257 if joint else 0.2
    assert abs(ft / abs(fn) / mu - 1) < 0.01, (ft, fn)


def test_joint_bonds_become_joint_contacts_in_a_specimen():
    # a plane through the middle of a smoke UCS prism: every bond across it becomes a joint contact
    # (no tensile strength), none elsewhere; the specimen stays one body per side
    from demcut.virtual_tests import _bonded
    from demcut.packing import PackingSpec, get_packing
    pk = get_packing(PackingSpec(box=(0.016, 0.016, 0.032), mean_radius=1e-3, seed=0))
    sim = _bonded(MAT, pk.pos, pk.radius, 0.7, False, 0)
    nb0 = (sim.kind[:sim.nb] == INTACT).sum()
    j = Joints(1.0, dip_deg=0.0, offset=0.016)
    sim = _bonded(MAT, pk.pos, pk.radius, 0.7, False, 0, joints=j, porosity=pk.porosity)
    i, k = sim.ii[:sim.nb], sim.jj[:sim.nb]
    cross = (sim.pos[i, 2] - 0.016) * (sim.pos[k, 2] - 0.016) < 0
    assert cross.sum() > 20
    assert np.all(sim.crack_type[:sim.nb][cross] == JOINT) and np.all(sim.kind[:sim.nb][cross] == BROKEN)
    assert np.all(sim.kind[:sim.nb][~cross] == INTACT) and (~cross).sum() == nb0 - cross.sum()
    assert np.all(sim.sig_t[:sim.nb][cross] == 0.0)
    # contacts across the plane from the neighbour list are smooth joints too, their closure referred to
    # the grains' separation along the normal at bonding
    ci, cj = sim.ii[sim.nb:], sim.jj[sim.nb:]
    cc = (sim.pos[ci, 2] - 0.016) * (sim.pos[cj, 2] - 0.016) < 0
    assert np.all(sim.crack_type[sim.nb:][cc] == JOINT) and np.all(sim.crack_type[sim.nb:][~cc] == 0)
    np.testing.assert_allclose(sim.crack_pos[sim.nb:][cc, 0], np.abs(sim.pos[cj[cc], 2] - sim.pos[ci[cc], 2]))


def test_joint_cohesion_is_the_planes_and_is_shared_by_the_pairs_in_contact():
    # a horizontal joint with cohesion through a smoke prism: its pairs' cohesive forces add up to cohesion x
    # the plane's area (the Delesse estimate) at bonding, and still do after the upper half is lifted off
    # part of the plane, over the pairs that still touch (mechanisms/joints.py, share_cohesion)
    from demcut.mechanisms.joints import share_cohesion
    from demcut.packing import PackingSpec, get_packing
    from demcut.virtual_tests import _bonded
    pk = get_packing(PackingSpec(box=(0.016, 0.016, 0.032), mean_radius=1e-3, seed=0))
    j = Joints(1.0, dip_deg=0.0, offset=0.016, cohesion=2e6)
    sim = _bonded(MAT, pk.pos, pk.radius, 0.7, False, 0, joints=j, porosity=pk.porosity)
    jc = sim.joint_cohesion
    k = jc["pairs"]
    total = jc["strength"].sum()
    assert abs(total / (2e6 * 0.016 * 0.016) - 1) < 0.15           # the plane's area, to the estimate's 15 %
    assert sim.coh[k].sum() == pytest.approx(total, rel=1e-12)
    # press the upper half onto the plane by 0.1 um (every pair closes), then lift its x < 8 mm side by 1 um
    above = sim.pos[:, 2] > 0.016
    sim.pos[above, 2] -= 1e-7
    sim.pos[above & (sim.pos[:, 0] < 0.008), 2] += 1e-6
    share_cohesion(sim)
    d = sim.pos[sim.jj[k]] - sim.pos[sim.ii[k]]
    closed = sim.crack_pos[k, 0] - np.abs(d[:, 2]) > 0
    assert 0.2 < closed.mean() < 0.8
    assert sim.coh[k][closed].sum() == pytest.approx(total, rel=1e-12)


def test_worn_flat_distance():
    # the truncated pick: below the flat and inside its radius the flat is nearest (normal -axis),
    # beside the rim the rim is, above it the side is (as without a flat); no flat = the plain tip
    c = np.zeros(3); a = np.array([0.0, 0, 1])
    al = math.radians(40); rt = 1e-3
    s_f, rho_f = flat_geometry(40.0, rt, 1.0e-3)         # on the sphere: D/2 < rt cos(alpha)
    assert s_f == pytest.approx(-math.sqrt(rt ** 2 - 0.25e-6))
    g = np.array([math.sin(al), math.cos(al), rt, 0.2, s_f, rho_f])
    d, nx, ny, nz = pick_distance(0.2e-3, 0.0, s_f - 0.3e-3, c, a, g)
    assert d == pytest.approx(0.3e-3) and nz == -1.0
    # from the rim, in a direction between the flat's normal and the sphere's normal there (30 deg)
    d, *n = pick_distance(rho_f + 0.28 * 0.5e-3, 0.0, s_f - 0.96 * 0.5e-3, c, a, g)
    assert d == pytest.approx(0.5e-3, rel=1e-9)
    # farther out the sphere above the rim is nearer than the rim
    d, *n = pick_distance(rho_f + 0.3e-3, 0.0, s_f - 0.4e-3, c, a, g)
    assert d == pytest.approx(math.hypot(rho_f + 0.3e-3, s_f - 0.4e-3) - rt, rel=1e-9) and d < 0.5e-3
    p = (2e-3, 0.0, 1e-3)
    assert pick_distance(*p, c, a, g) == cone_distance(*p, c, a, math.sin(al), math.cos(al), rt)
    g0 = g.copy(); g0[4:] = 0.0
    assert pick_distance(0.1e-3, 0.0, -2e-3, c, a, g0) == cone_distance(0.1e-3, 0.0, -2e-3, c, a, math.sin(al),
                                                                         math.cos(al), rt)
    # the flat's position is continuous where it leaves the sphere for the cone
    D = 2 * rt * math.cos(al)
    assert flat_geometry(40.0, rt, D * (1 - 1e-9))[0] == pytest.approx(flat_geometry(40.0, rt, D * (1 + 1e-9))[0],
                                                                         abs=1e-9)


def test_wear_blunter_tip_more_force_smoke():
    # same rock, same depth (1 mm, elastic): a 2 mm tip and a 2 mm worn flat load more grains than the
    # 0.5 mm tip. The contact law is linear (a wall spring per grain), so the force follows the number of
    # grains touched; at 2 mm grains the blunt tips gave 2.2-2.3x. Bound 1.5x: well above the tip-to-tip
    # placement scatter, far below what was measured.
    st = IndentationSetup(resolution=2e-3, max_depth=1.0e-3, record_every=200, stop_at_chip=False)
    sharp = run_indentation(MAT, Pick(), st, elastic=True)
    blunt = run_indentation(MAT, Pick(), st, elastic=True, mechanisms=(Wear(2e-3),))
    flat = run_indentation(MAT, Pick(), st, elastic=True, mechanisms=(Wear(0.5e-3, flat_diameter=2e-3),))
    assert blunt.force_cutting[-1] > 1.5 * sharp.force_cutting[-1]
    assert flat.force_cutting[-1] > 1.5 * sharp.force_cutting[-1]
    assert blunt.info["mechanisms"]["wear"]["tip_radius"] == 2e-3


def test_checkpoint_binds_to_mechanisms(tmp_path):
    st = LinearCutSetup(resolution=2e-3, travel=2e-3, record_every=500)
    calls = {"n": 0}

    def stop(*a):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt

    part = run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, progress=stop, mechanisms=(Moisture(0.77, 1.0),))
    assert part.interrupted
    with pytest.raises(ValueError, match="checkpoint was written with mechanisms") as e:
        run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, resume=True)
    assert "\n" not in str(e.value)
    with pytest.raises(ValueError):
        run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, resume=True, mechanisms=(Moisture(0.70, 1.0),))
    rest = run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, resume=True, mechanisms=(Moisture(0.77, 1.0),))
    assert not rest.interrupted


def test_cut_volume_is_reported_raw(monkeypatch):
    # defect: the volume was clamped with a running maximum before anyone saw it, so a volume that goes
    # down (an accounting error) was invisible to the monotonicity tests. Feed the driver a detached set
    # that shrinks once: the reported volume must show the fall.
    import demcut.cutting as C
    real = C.detached_mask
    calls = {"n": 0}

    def shrinking(n, bi, bj, base):
        det, lab = real(n, bi, bj, base)
        calls["n"] += 1
        if calls["n"] == 3:                  # a later fragment update: pretend everything is loose
            det = np.ones(n, bool)
        return det, lab

    monkeypatch.setattr(C, "detached_mask", shrinking)
    r = run_linear_cut(MAT, Pick(), LinearCutSetup(resolution=2e-3, travel=3e-3, record_every=200))
    assert np.any(np.diff(r.cut_volume) < 0), r.cut_volume


def test_indentation_setup_contract_fields():
    # defect: the indentation had its own 50 mm3 chip_volume; the contract's field is min_chip_volume (the
    # study's 10 mm3), and the run stops at a (1 - drop_fraction) force drop after the chip
    st = IndentationSetup()
    assert st.min_chip_volume == 10e-9 and st.drop_fraction == 0.3
    assert not hasattr(st, "chip_volume")


def test_indentation_stops_at_force_drop_after_chip():
    st = IndentationSetup(resolution=2e-3, max_depth=2.5e-3, record_every=200)
    r = run_indentation(MAT, Pick(), st)
    chip = r.info["chip_at"]
    assert chip is not None and r.info["chip_volume"] >= st.min_chip_volume
    d, f = r.displacement, r.force_cutting
    peak = np.maximum.accumulate(f)
    after = d >= chip - 1e-12
    stop_now = after & ((f < (1 - st.drop_fraction) * peak) | (d >= chip + st.after_chip - 1e-12))
    # the run ends at the first sample after the chip where the force has dropped or after_chip is run
    assert stop_now[-1] and not stop_now[:-1].any()
    assert r.info["chip_by"] == "detached body"


def _scripted_indentation(script, lost_contact_travel):
    """The chunk loop of an indentation with a scripted force (kN, one value per 0.1 mm of depth) and no
    detached body anywhere (two grains bonded to each other, both in the base)."""
    from demcut import cutting
    pos = np.array([[0.0, 0, 0], [2e-3, 0, 0]])
    sim = Simulation(pos, np.array([1e-3, 1e-3]), 2700.0, material_par(MAT, damping=0.7))
    sim.bond(pairs=np.array([[0, 1]]), tensile=1e6, cohesion=1e6)
    sim.dt = sim.critical_dt()
    forces = iter(script)
    depth = iter(np.arange(1, len(script) + 1) * 0.1e-3)
    seen = {"d": 0.0}

    def disp():
        return seen["d"]

    def force(pf):
        seen["d"] = next(depth)
        return next(forces) * 1e3, 0.0, 0.0
    hist, meta = cutting._new_hist(), {"volume": 0.0, "vtk_done": 0, "volume_baseline": 0.0, "loose0": []}
    cutting._drive(sim, kind="indent", total_steps=len(script) * 5, disp_of=disp, force_of=force,
                   base_mask=np.ones(2, bool), porosity=0.4, out_dir=None, progress=None, record_every=5,
                   vtk_at=[], hist=hist, meta=meta, t_prev=0.0, chip_volume=10e-9, after_chip=1e-3,
                   drop_fraction=0.3, lost_contact_travel=lost_contact_travel)
    return hist, meta


def test_an_indentation_that_loses_the_rock_ahead_of_the_tip_has_chipped():
    # the force rises to 1 kN and stays under LOST_CONTACT_SHARE of it from 0.6 mm for 0.3 mm (the travel the
    # rule asks here): the first chip is at 0.6 mm, and the drop rule then ends the run at once
    hist, meta = _scripted_indentation([0.2, 0.6, 1.0, 0.7, 0.3, 0.02, 0.01, 0.03, 0.01, 0.5, 2.0], 0.3e-3)
    assert meta["chip_by"] == "lost contact" and meta["chip_at"] == pytest.approx(0.6e-3)
    assert meta["stopped_by"] == "force drop" and len(hist["fc"]) == 9


def test_a_grain_breaking_loose_under_the_tip_is_not_a_chip():
    # the same fall for only 0.2 mm, then the tip meets rock again: no chip, the run goes on to its end
    hist, meta = _scripted_indentation([0.2, 0.6, 1.0, 0.7, 0.3, 0.02, 0.01, 0.5, 2.0, 3.0, 2.5], 0.3e-3)
    assert meta.get("chip_at") is None and meta.get("stopped_by") is None and len(hist["fc"]) == 11
