"""demcut verification: elastic cone indentation (Sneddon), energy balance, determinism, symmetric
cut, resume, elastic modulus scaling, and the JCFpm reference workload. CI-fast sizes; the
tolerances say why they are what they are."""
import math
from dataclasses import replace

import numpy as np
import pytest

from demcut import (IndentationSetup, LinearCutSetup, Pick, run_indentation, run_linear_cut,
                    table5_material)
from demcut.virtual_tests import ucs_test

MAT = table5_material()


@pytest.fixture(scope="module")
def elastic_props():
    # E and nu of the assembly from an elastic virtual UCS at the same particle size
    u = ucs_test(MAT, 1e-3, "smoke", elastic=True, max_strain=2e-3, ucs_guess=20e6, young_guess=3e9)
    return u.young, u.poisson


@pytest.fixture(scope="module")
def elastic_indent():
    # mass scaling 100 keeps the 0.5 m/s indentation quasi-static (v / c ~ 0.005) in few steps;
    # frictionless pick as in Sneddon's problem
    st = IndentationSetup(resolution=1e-3, max_depth=2e-3, model_region=(0.018, 0.02, 0.014),
                          mass_scaling=100.0, record_every=100, grade_factor=2.0, grade_length=4e-3,
                          pack_region=None)
    return run_indentation(MAT, Pick(friction=0.0), st, elastic=True)


def test_elastic_assembly_modulus(elastic_props):
    E, nu = elastic_props
    # Table 5's E_c = 3.0 GPa gives the paper's macro E (3.10 GPa for layer b) within 15 %; a bonded
    # packing with gamma = 1.2 has 0 < nu < 0.3
    assert 2.6e9 < E < 3.6e9
    assert 0.0 < nu < 0.3


def test_sneddon_cone(elastic_indent, elastic_props):
    E, nu = elastic_props
    r = elastic_indent
    h, F = r.displacement, r.force_cutting
    al = math.radians(40.0)
    # Scaling: fitted where h > 2 mean radii (below that the pick loads single particles and F ~ h).
    # The local exponent rises towards 2 with h / r (1.8 at h = 4 r at this resolution): band 1.6-2.3.
    sel = h > 1.0e-3
    expo = np.polyfit(np.log(h[sel]), np.log(F[sel]), 1)[0]
    assert 1.6 < expo < 2.3, expo
    # Prefactor at h = 2 mm: Sneddon is approximate for a 40 deg half-angle (10-25 %), the modelled
    # region is clamped 9-14 contact radii away (stiffer, order 10-30 %), and the contact radius is
    # only ~2 particle radii (discrete, stiffer surface layer): band 0.8-2.0 here, tighter in the
    # slow test at 0.5 mm.
    k = int(np.argmax(h))
    sneddon = 2 / math.pi * E / (1 - nu ** 2) * math.tan(al) * h[k] ** 2
    assert 0.8 < F[k] / sneddon < 2.0, F[k] / sneddon


def test_energy_balance_elastic(elastic_indent):
    # pick work = strain energy + kinetic + damping + friction within 2 % (issue 3)
    e = elastic_indent.info["energy"]
    assert abs(e["relative_error"]) < 0.02, e
    assert e["bond_break"] == 0.0


@pytest.fixture(scope="module")
def smoke_cut():
    return run_linear_cut(MAT, Pick(), LinearCutSetup(resolution=2e-3, travel=6e-3, record_every=500))


def test_energy_balance_fracturing_cut(smoke_cut):
    # with bonds breaking: work = strain + kinetic + damping + friction + released bond energy, 2 %
    e = smoke_cut.info["energy"]
    assert abs(e["relative_error"]) < 0.02, e
    assert smoke_cut.cracks_tensile[-1] + smoke_cut.cracks_shear[-1] > 0


def test_cut_volume_monotone_and_cutting_resists(smoke_cut):
    r = smoke_cut
    eng = r.displacement > 2e-3
    assert r.force_cutting[eng].mean() > 0
    # the raw cut volume (the driver no longer clamps it with a running maximum)
    assert np.all(np.diff(r.cut_volume) >= 0)


def test_the_cut_lists_its_pieces_and_they_add_up_to_the_cut_volume(smoke_cut):
    """info lists the bodies the cut detached (as femcut lists its fragments). Their bulk volumes add up to the
    last cut volume, which is the same count (detached grains, less those loose before the pick moved) made
    once more at the end: an accounting identity, to round-off. The chips are the pieces of at least
    min_chip_volume, largest first."""
    info = smoke_cut.info
    pieces_total = info["fragment_volume_m3"]
    assert info["n_fragments"] > 0 and pieces_total > 0
    assert abs(pieces_total - smoke_cut.cut_volume[-1]) <= 1e-9 * pieces_total
    chips = info["chip_volumes_m3"]
    assert chips == sorted(chips, reverse=True)
    assert all(v >= LinearCutSetup().min_chip_volume for v in chips) and sum(chips) <= pieces_total


def _mirrored_packing(orig):
    from demcut.packing import Packing

    def mirrored(spec):
        p = orig(spec)
        pos = p.pos.copy()
        pos[:, 1] = spec.box[1] - pos[:, 1]
        return Packing(pos, p.radius, p.box, p.porosity, spec)
    return mirrored


def test_mirrored_packing_flips_side_force():
    # Chirality of the kernels (torques, shear history rotation, pick contact): mirroring the packing
    # in y must flip the side force and keep the other two. With fracture a cut is chaotic (rounding
    # differences from another summation order grow until the crack pattern differs), so this is
    # checked on the elastic cut (bonds unbreakable), where the mirrored run stays the mirror image:
    # 1e-3 of the cutting force allows rounding-level drift, a sign error would give O(1).
    import demcut.cutting as C
    st = LinearCutSetup(resolution=2e-3, travel=2e-3, record_every=500)
    a = run_linear_cut(MAT, Pick(), st, elastic=True)
    orig = C.get_packing
    C.get_packing = _mirrored_packing(orig)
    try:
        b = run_linear_cut(MAT, Pick(), st, elastic=True)
    finally:
        C.get_packing = orig
    scale = np.abs(a.force_cutting).max()
    assert np.abs(a.force_side).max() > 1e-3 * scale      # there is a side force to flip
    np.testing.assert_allclose(b.force_side, -a.force_side, atol=1e-3 * scale)
    np.testing.assert_allclose(b.force_cutting, a.force_cutting, atol=1e-3 * scale)
    np.testing.assert_allclose(b.force_normal, a.force_normal, atol=1e-3 * scale)


@pytest.mark.slow
def test_symmetric_cut_side_force_coarse():
    # A symmetric cut's expected side force is 0: the packings are statistically mirror-symmetric, so
    # a packing and its mirror image are equally likely and their mean is an unbiased (antithetic)
    # estimate of it. Fracture is chaotic, so the mirrored run is not the exact mirror and the pair
    # mean is not 0 by construction: it fails if the kernels or the set-up favour one side. 1 mm
    # particles, the full 20 mm, mass scaling 16 (kinetic < 1 % of the work): pair mean within 5 % of
    # the mean cutting force (a single run gave 10.6 % at this resolution).
    import demcut.cutting as C
    st = LinearCutSetup(resolution=1e-3, mass_scaling=16.0)
    a = run_linear_cut(MAT, Pick(), st)
    orig = C.get_packing
    C.get_packing = _mirrored_packing(orig)
    try:
        b = run_linear_cut(MAT, Pick(), st)
    finally:
        C.get_packing = orig
    eng = a.displacement > 3e-3
    side = 0.5 * (a.force_side[eng].mean() + b.force_side[eng].mean())
    fc = 0.5 * (a.force_cutting[eng].mean() + b.force_cutting[eng].mean())
    print("side", a.force_side[eng].mean(), b.force_side[eng].mean(), "fc", fc)
    assert abs(side) < 0.05 * fc


def test_same_seed_same_result():
    st = LinearCutSetup(resolution=2e-3, travel=3e-3, record_every=500)
    a = run_linear_cut(MAT, Pick(), st)
    b = run_linear_cut(MAT, Pick(), st)
    for f in ("displacement", "force_cutting", "force_normal", "force_side", "cut_volume", "cracks_tensile"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f


def test_mass_scaling_is_a_velocity_change():
    # Every law here is rate-free (springs on displacement increments, Coulomb friction, local damping
    # ~ |F| sign(v)), so the equations of motion are unchanged by t -> k t, m -> k^2 m: mass scaling k^2
    # at pick speed v is the same run as no scaling at k v. With k a power of 2 every scaling is exact in
    # floating point, so the histories agree to the bit. This is why a velocity effect in this model is an
    # inertial one, and why mass scaling cannot be used to study it.
    base = LinearCutSetup(resolution=2e-3, travel=3e-3, record_every=500)
    a = run_linear_cut(MAT, Pick(), base)
    b = run_linear_cut(MAT, Pick(), replace(base, mass_scaling=4.0, velocity=0.5 * base.velocity))
    assert a.steps == b.steps
    for f in ("displacement", "force_cutting", "force_normal", "cut_volume", "cracks_tensile", "cracks_shear"):
        assert np.allclose(getattr(a, f), getattr(b, f), rtol=1e-12, atol=0.0), f
    assert a.cracks_tensile[-1] + a.cracks_shear[-1] > 0  # a fracturing run, not a trivial one


def test_interrupt_and_resume(tmp_path):
    st = LinearCutSetup(resolution=2e-3, travel=3e-3, record_every=500)
    full = run_linear_cut(MAT, Pick(), st)
    calls = {"n": 0}

    def stop(step, total, d, f, el):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt

    part = run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, progress=stop)
    assert part.interrupted and (tmp_path / "checkpoint.npz").exists()
    assert len(part.displacement) == 5
    rest = run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, resume=True)
    assert not rest.interrupted and rest.steps == full.steps
    # same physics after resume; the contact list is rebuilt at other times, so sums may differ in
    # the last bits: 1e-6 relative on the force history
    np.testing.assert_allclose(rest.force_cutting, full.force_cutting, rtol=1e-6, atol=1e-6 * abs(full.force_cutting).max())


def test_a_killed_run_resumes_from_its_periodic_checkpoint(tmp_path, monkeypatch):
    """A process that dies without Ctrl-C (killed, out of memory) writes no checkpoint at the end: it resumes
    from the last periodic one. Here a checkpoint after every chunk, and an exception other than
    KeyboardInterrupt in the 5th chunk's progress call, so the 4th chunk's checkpoint is the last."""
    from demcut import cutting
    monkeypatch.setattr(cutting, "CHECKPOINT_EVERY_S", 0.0)
    st = LinearCutSetup(resolution=2e-3, travel=3e-3, record_every=500)
    full = run_linear_cut(MAT, Pick(), st)

    class Killed(Exception):
        pass
    calls = {"n": 0}

    def kill(step, total, d, f, el):
        calls["n"] += 1
        if calls["n"] == 5:
            raise Killed

    with pytest.raises(Killed):
        run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, progress=kill)
    assert (tmp_path / "checkpoint.npz").exists()
    rest = run_linear_cut(MAT, Pick(), st, out_dir=tmp_path, resume=True)
    assert not rest.interrupted and rest.steps == full.steps
    assert not (tmp_path / "checkpoint.npz").exists()            # finished: nothing left to resume
    np.testing.assert_allclose(rest.force_cutting, full.force_cutting, rtol=1e-6, atol=1e-6 * abs(full.force_cutting).max())


def test_modulus_scales_with_contact_modulus():
    # E of the assembly is linear in the contact/bond modulus (the calibration relies on it): 3 %
    a = ucs_test(MAT, 2e-3, "smoke", elastic=True, max_strain=1.5e-3)
    m2 = replace(MAT, contact_modulus=2 * MAT.contact_modulus, bond_modulus=2 * MAT.bond_modulus)
    b = ucs_test(m2, 2e-3, "smoke", elastic=True, max_strain=1.5e-3)
    assert abs(b.young / a.young / 2 - 1) < 0.03


@pytest.mark.slow
def test_sneddon_cone_fine():
    # 0.5 mm particles: contact radius ~4 particle radii at h = 2 mm; exponent 1.8-2.2, prefactor
    # within 0.8-1.6 (Sneddon's 10-25 % for a 40 deg cone plus the clamped region's stiffening)
    u = ucs_test(MAT, 0.5e-3, "smoke", elastic=True, max_strain=2e-3, ucs_guess=20e6, young_guess=3e9)
    st = IndentationSetup(resolution=0.5e-3, max_depth=2e-3, model_region=(0.018, 0.02, 0.014),
                          mass_scaling=100.0, record_every=200, grade_factor=3.0, grade_length=5e-3,
                          pack_region=None)
    r = run_indentation(MAT, Pick(friction=0.0), st, elastic=True)
    h, F = r.displacement, r.force_cutting
    sel = h > 1.0e-3
    expo = np.polyfit(np.log(h[sel]), np.log(F[sel]), 1)[0]
    k = int(np.argmax(h))
    sneddon = 2 / math.pi * u.young / (1 - u.poisson ** 2) * math.tan(math.radians(40)) * h[k] ** 2
    print("exponent", expo, "F/Sneddon", F[k] / sneddon, "E", u.young, "nu", u.poisson, "n", r.n_bodies)
    assert 1.8 < expo < 2.2, expo
    assert 0.8 < F[k] / sneddon < 1.6, F[k] / sneddon
    assert abs(r.info["energy"]["relative_error"]) < 0.02


def test_indentation_stops_at_first_chip():
    # Single cycle to the first chip, as in the lab: after the first detached body of >= min_chip_volume
    # (or at max_depth without one) the run ends once the force has dropped below (1 - drop_fraction) of
    # its peak, or `after_chip` of travel after the chip, whichever first, so the curve's maximum is the
    # peak before the first chip. 2 mm grains, layer b (Table 5), 2.5 mm max depth: this packing chips
    # before that.
    st = IndentationSetup(resolution=2e-3, max_depth=2.5e-3, record_every=200)
    r = run_indentation(MAT, Pick(), st)
    chip = r.info["chip_at"]
    assert chip is not None and r.info["chip_volume"] >= st.min_chip_volume
    # stopped within after_chip + one fragment interval (5 chunks) of the chip
    step_travel = st.velocity * r.info["dt"] * st.record_every * 5
    assert chip <= r.displacement[-1] <= chip + st.after_chip + step_travel + 1e-9
    # the raw cut volume (no running maximum)
    assert np.all(np.diff(r.cut_volume) >= 0)
