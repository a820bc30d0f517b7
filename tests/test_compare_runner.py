"""The solver plumbing of compare (docs/solver-api.md) driven by a closed-form stand-in solver."""
import csv
import json

import pytest

from compare import runner
from compare.case import without_model
from compare.errors import RockcutError




def test_run_writes_result_and_history(study, fake, tmp_path):
    out = tmp_path / "run"
    summary = runner.run_test(study, "b", "dem", "linear_cut", "coarse", out, log=lambda *a: None)
    result = json.loads((out / "result.json").read_text())
    for key in ("method", "test", "layer", "fidelity", "seed", "fmax_kn", "fpeak_kn", "fmean_kn", "fnormal_mean_kn",
                "fside_mean_kn", "volume_cm3", "se_kwh_m3", "icr_m3_h", "cracks_tensile", "cracks_shear",
                "n_bodies", "steps", "wall_s"):
        assert key in result, key
    assert result["fmax_kn"] == pytest.approx(1.6, rel=0.01)
    assert result["volume_cm3"] == pytest.approx(0.42, rel=1e-6)
    assert result["se_kwh_m3"] == pytest.approx(summary["se_kwh_m3"])
    rows = list(csv.DictReader(open(out / "history.csv")))
    assert list(rows[0]) == ["displacement_mm", "fc_kn", "fn_kn", "fs_kn", "volume_cm3", "cracks_tensile", "cracks_shear"]
    assert float(rows[-1]["displacement_mm"]) == pytest.approx(20.0)
    cal = json.loads((out / "calibration.json").read_text())
    assert cal["ucs_mpa"] == pytest.approx(1.03 * 21.35) and cal["rel_error"]["ucs_mpa"] == pytest.approx(0.03)


def test_calibration_is_cached_and_reused(study, fake, tmp_path):
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "one", log=lambda *a: None)
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "two", log=lambda *a: None)
    assert fake.CALLS["calibrate"] == 1
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "three", seed=7, log=lambda *a: None)
    assert fake.CALLS["calibrate"] == 2              # another seed is another packing: calibrate again


def test_interrupted_run_leaves_partial_result(study, fake, tmp_path):
    fake.INTERRUPT_AT["step"] = 300
    out = tmp_path / "cut"
    runner.run_test(study, "b", "dem", "linear_cut", "coarse", out, log=lambda *a: None)
    result = json.loads((out / "result.json").read_text())
    assert result["interrupted"] is True and result["steps"] == 3000
    assert result["travel_mm"] == pytest.approx(20.0 * 299 / 1000)


def test_bad_arguments_fail_before_any_work(study, fake, tmp_path):
    out = tmp_path / "untouched"
    with pytest.raises(RockcutError, match="--velocity"):
        runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, velocity=-1.0)
    with pytest.raises(RockcutError, match="--resume"):
        runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, resume=True)
    assert not out.exists() and fake.CALLS["calibrate"] == 0


def test_reconcile_reports_each_disagreement(study, fake, tmp_path):
    from compare.reconcile import reconcile_layer
    lines = []
    rep = reconcile_layer(study, "b", methods=("dem",), fidelity="coarse", out_dir=tmp_path, log=lines.append)
    e = rep["methods"]["dem"]
    assert e["calibration_error"]["ucs_mpa"] == pytest.approx(0.03)
    # the stand-in's indentation peak is about 2.0 kN: +36 % on the lab's 1.468 kN, inside its 95 % CI (0.75-2.19)
    assert e["indentation_vs_lab"]["rel"] == pytest.approx(2.0 / 1.468 - 1, abs=0.01)   # sampled just below 2 mm
    assert e["indentation_vs_lab"]["inside_ci95"]
    comp = e["linear_cut_vs_paper"]
    assert comp["fmax_kn"]["rel"] == pytest.approx(1.6 / 1.5 - 1, abs=0.01)
    assert comp["volume_cm3"]["rel"] == pytest.approx(0.0, abs=1e-6)
    assert "icr_vs_field" in comp
    assert (tmp_path / "reconcile.json").is_file()
    assert any("OUTSIDE" in ln or "inside" in ln for ln in lines)


def test_reconcile_classifies_by_the_indentation_fmax(study, fake, tmp_path):
    """Table 6 uses the indentation F-max. The stand-in's indentation peak (~2.0 kN, just under the 2 kN band edge)
    and its linear cut's F-bar-max (1.6 kN) are both 'easy' for b; push the indentation force up and the class
    must follow it, whatever the linear cut says."""
    from compare.reconcile import reconcile_layer
    original = fake.run_indentation

    def stronger(*args, **kwargs):
        res = original(*args, **kwargs)
        res.force_cutting[:] *= 1.6                 # peak ~3.2 kN: 'middle' by F-max
        return res
    fake.run_indentation = stronger
    try:
        rep = reconcile_layer(study, "b", methods=("dem",), fidelity="coarse", out_dir=tmp_path, log=lambda *a: None)
    finally:
        fake.run_indentation = original
    c = rep["methods"]["dem"]["class"]
    assert c["levels"]["fmax_kn"] == "middle" and c["class"] == "middle" and c["fmax_from"] == "indentation"
    emp = rep["methods"]["dem"]["linear_cut_vs_empirical"]
    assert emp["depth_mm"] == 2.0 and set(emp["estimates_kn"]) == {"evans_1984", "goktan_1997", "roxborough_liu_1995"}


def test_fracture_energy_reaches_femcut_always_and_demcut_with_softening_bonds(study):
    """G = K_Ic^2 (1 - nu^2) / E from the layer's toughness, or from 0.145 x BTS without one; demcut gets it
    only with [model] dem_bonds = "softening" (brittle bonds are the reference study's)."""
    import dataclasses
    import demcut
    import femcut
    lay = study.layer("b")
    shared = study.model["fem_toughness_mpa_m05"]      # the reference case's one K_Ic for every layer (femcut)
    g_of = lambda kic: (kic * 1e6) ** 2 * (1 - lay.poisson ** 2) / (lay.e_gpa * 1e9)
    assert runner.calibration_inputs(study, "b", femcut, "smoke")[0]["fracture_energy"] == \
        pytest.approx(g_of(shared), rel=1e-12)
    # without it, the estimate from the layer's BTS
    study = without_model(study, "fem_toughness_mpa_m05")
    expected = g_of(0.145 * lay.bts_mpa)
    fem_targets, _, _ = runner.calibration_inputs(study, "b", femcut, "smoke")
    assert fem_targets["fracture_energy"] == pytest.approx(expected, rel=1e-12)
    dem_targets, _, _ = runner.calibration_inputs(study, "b", demcut, "smoke")
    assert "fracture_energy" not in dem_targets
    soft = dataclasses.replace(study, setups={**study.setups, "model": {**study.model, "dem_bonds": "softening"}})
    assert runner.calibration_inputs(soft, "b", demcut, "smoke")[0]["fracture_energy"] == fem_targets["fracture_energy"]
    # the switch and a given toughness change the calibration's cache key
    assert runner._calibration_key(soft, "b", "dem", "smoke", 0, demcut) != runner._calibration_key(study, "b", "dem", "smoke", 0, demcut)
    tough = dataclasses.replace(lay, properties={**lay.properties, "fracture_toughness_mpa_m05": 1.2})
    given = dataclasses.replace(study, layers={**study.layers, "b": tough})
    g = runner.calibration_inputs(given, "b", femcut, "smoke")[0]["fracture_energy"]
    assert g == pytest.approx(1.2e6 ** 2 * (1 - lay.poisson ** 2) / (lay.e_gpa * 1e9), rel=1e-12)


def test_grain_contacts_of_the_model_reach_demcuts_calibration_start_only(study):
    """[model] dem_grain_friction and dem_rolling_resistance are set in demcut's start material (from the
    layer's micro-properties where it has them, else demcut's own start), so the layer is calibrated with
    them; they change demcut's calibration key and nothing of femcut's."""
    import dataclasses
    import demcut
    import femcut
    model = {"dem_grain_friction": 0.5, "dem_rolling_resistance": 0.3}
    rough = dataclasses.replace(study, setups={**study.setups, "model": {**study.model, **model}})
    for layer in ("b", "a"):                      # b has Table 5 micro-properties, a has none
        plain = runner.calibration_inputs(study, layer, demcut, "smoke")[2]
        start = runner.calibration_inputs(rough, layer, demcut, "smoke")[2]
        assert start.friction == 0.5 and start.rolling_resistance == 0.3
        base = plain if plain is not None else demcut.start_material(*(
            runner.lab_targets(study.layer(layer))[k] for k in ("density", "young", "ucs", "bts")))
        assert dataclasses.replace(start, friction=base.friction, rolling_resistance=0.0) == base
        assert (runner._calibration_key(rough, layer, "dem", "smoke", 0, demcut)
                != runner._calibration_key(study, layer, "dem", "smoke", 0, demcut))
    assert runner.calibration_inputs(rough, "b", femcut, "smoke") == runner.calibration_inputs(study, "b", femcut, "smoke")


def test_flat_joint_bonds_reach_demcuts_calibration_start_only(study):
    """[model] dem_bonds = "flat_joint" starts demcut's calibration from its flat-joint start (moment factor 1,
    gamma 1.2) with the study's slit fraction, brittle (no fracture energy); femcut's inputs do not change."""
    import dataclasses
    import demcut
    import femcut
    model = {"dem_bonds": "flat_joint", "dem_slit_fraction": 0.2}
    flat = dataclasses.replace(study, setups={**study.setups, "model": {**study.model, **model}})
    for layer in ("b", "aD"):
        targets, _, start = runner.calibration_inputs(flat, layer, demcut, "smoke")
        assert start.bond_law == "flat_joint" and start.slit_fraction == 0.2
        assert start.moment_contribution == 1.0 and start.bond_range == 1.2
        assert "fracture_energy" not in targets
        demcut.engine.material_par(start, damping=0.7)           # a start the solver accepts
        assert (runner._calibration_key(flat, layer, "dem", "smoke", 0, demcut)
                != runner._calibration_key(study, layer, "dem", "smoke", 0, demcut))
    assert runner.calibration_inputs(flat, "b", femcut, "smoke") == runner.calibration_inputs(study, "b", femcut, "smoke")


def test_fitted_bond_friction_is_a_fourth_target_of_demcut_only(study):
    import dataclasses
    import demcut
    import femcut
    fitted = dataclasses.replace(study, setups={**study.setups, "model": {"dem_bond_friction": "fitted"}})
    assert runner.calibration_inputs(fitted, "b", demcut, "smoke")[0]["fit_friction_angle"] is True
    assert "fit_friction_angle" not in runner.calibration_inputs(study, "b", demcut, "smoke")[0]
    assert "fit_friction_angle" not in runner.calibration_inputs(fitted, "b", femcut, "smoke")[0]
    assert (runner._calibration_key(fitted, "b", "dem", "smoke", 0, demcut)
            != runner._calibration_key(study, "b", "dem", "smoke", 0, demcut))


def test_brazilian_strip_of_the_model_reaches_femcuts_calibration_only(study):
    import dataclasses
    import demcut
    import femcut
    wide = dataclasses.replace(study, setups={**study.setups, "model": {"fem_brazilian_strip_deg": 12.0}})
    assert runner.calibration_inputs(wide, "b", femcut, "smoke")[0]["bts_strip_half_angle_deg"] == 12.0
    assert "bts_strip_half_angle_deg" not in runner.calibration_inputs(study, "b", femcut, "smoke")[0]
    assert "bts_strip_half_angle_deg" not in runner.calibration_inputs(wide, "b", demcut, "smoke")[0]
    assert (runner._calibration_key(wide, "b", "fem", "smoke", 0, femcut)
            != runner._calibration_key(study, "b", "fem", "smoke", 0, femcut))


def test_rockcut_lab_tests_femcut_with_the_strip_it_was_calibrated_with(study, tmp_path, monkeypatch):
    """`rockcut lab` hands femcut's virtual test the study's Brazilian strip (the one its calibration used), and
    nothing when the study sets none. The calibration and the virtual test are stand-ins that record."""
    import dataclasses
    import types
    import femcut
    seen = []

    def fake_virtual_test(material, kind, **kw):
        seen.append(kw.get("bts_strip_half_angle_deg"))
        return types.SimpleNamespace(peak=4e6, young=3e9, confining_stress=0.0, strain=[0.0, 1e-3],
                                     stress=[0.0, 4e6], info={})

    rock = femcut.Material.from_lab(density=2750.0, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                                    friction_angle_deg=42.5)
    monkeypatch.setattr(runner, "calibration", lambda *a, **k: ({"ucs_mpa": 21.3}, rock))
    monkeypatch.setattr(femcut, "virtual_test", fake_virtual_test)
    wide = dataclasses.replace(study, setups={**study.setups, "model": {"fem_brazilian_strip_deg": 12.0}})
    runner.run_lab(wide, "b", "fem", "bts", "smoke", tmp_path / "wide", log=lambda *a: None)
    runner.run_lab(study, "b", "fem", "bts", "smoke", tmp_path / "plain", log=lambda *a: None)
    assert seen == [12.0, None]


def test_energy_shares_are_fractions_of_the_picks_work():
    from compare.runner import energy_shares
    fem = energy_shares({"energy": {"work_pick": 2.0, "damping": 0.5, "friction": 0.2, "kinetic": 0.1}})
    assert fem == {"damping": 0.25, "friction": 0.1, "kinetic": 0.05}
    dem = energy_shares({"energy": {"work": 4.0, "damping": 1.0, "friction": 1.0}})
    assert dem == {"damping": 0.25, "friction": 0.25, "kinetic": None}
    assert energy_shares({}) == {"damping": None, "friction": None, "kinetic": None}
