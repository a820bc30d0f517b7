"""Test conditions and mechanisms through compare: declared once, recorded, used or refused before any work."""
import json
import shutil

import pytest

from compare import runner
from compare.case import without_model
from compare.conditions import parse_conditions, parse_mechanisms
from compare.errors import RockcutError
from compare.inputs import MECHANISMS

from conftest import STUDY

QUIET = dict(log=lambda *a: None)



def test_condition_without_its_mechanism_is_recorded_and_changes_nothing(study, fake, tmp_path):
    base = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "base", **QUIET)
    wet = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "wet", **QUIET,
                          conditions={"water_state": "saturated"})
    saved = json.loads((tmp_path / "wet" / "result.json").read_text())
    assert saved["conditions"] == {"water_state": "saturated"} and saved["mechanisms"] == {}
    assert wet["fmax_kn"] == base["fmax_kn"]


def test_mechanism_on_reads_its_condition(study, fake, tmp_path):
    base = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "base", **QUIET)
    wet = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "wet", **QUIET,
                          conditions={"water_state": "saturated"}, mechanisms={"moisture": None})
    saved = json.loads((tmp_path / "wet" / "result.json").read_text())
    assert saved["mechanisms"] == {"moisture": 1.0}       # the default theta, written out
    # the stand-in scales its force by the strength factor: K_R^1 for layer b
    assert wet["fmax_kn"] == pytest.approx(0.77 * base["fmax_kn"], rel=1e-9)
    half = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "half", **QUIET,
                           conditions={"water_state": "humid"}, mechanisms={"moisture": 2.0})
    assert half["fmax_kn"] == pytest.approx(0.77 ** (2.0 * 0.5) * base["fmax_kn"], rel=1e-9)


def test_each_mechanism_reaches_the_solver_in_si(study, fake):
    lay = study.layer("b")
    objs = runner.solver_mechanisms("dem", fake, {"confinement": None, "joints": 25.0, "wear": 1.5, "rate": None},
                                    {"confining_stress_mpa": 5.0, "joint_spacing_mm": 40.0, "tip_radius_mm": 2.0,
                                     "loading_rate_mm_s": 1.0}, lay, 3, 0.5e-3)
    by = {type(o).__name__: o for o in objs}
    assert by["Confinement"].confining_stress == pytest.approx(5e6)
    assert by["Joints"] == fake.Joints(spacing=0.04, dip_deg=90.0, strike_deg=0.0, friction_angle_deg=25.0, seed=3)
    assert by["Wear"] == fake.Wear(tip_radius=2e-3, flat_diameter=1.5e-3)
    assert by["Rate"] == fake.Rate(loading_rate=1e-3, reference_rate=1e-5, sensitivity=0.05)


@pytest.mark.parametrize("conditions,mechanisms,message", [
    ({"confining_stress_mpa": 5.0}, {"joints": None}, "--mechanism joints reads joint_spacing_mm"),
    ({}, {"rate": None}, "--mechanism rate reads loading_rate_mm_s"),
])
def test_mechanism_without_its_condition_is_refused_before_work(study, fake, tmp_path, conditions, mechanisms, message):
    out = tmp_path / "untouched"
    with pytest.raises(RockcutError, match=message):
        runner.run_test(study, "b", "dem", "indentation", "smoke", out, conditions=conditions, mechanisms=mechanisms)
    assert not out.exists() and fake.CALLS["calibrate"] == 0


def test_mechanism_a_method_lacks_is_refused_before_work(study, fake, tmp_path, monkeypatch):
    monkeypatch.setattr(fake, "MECHANISMS", {k: v for k, v in fake.MECHANISMS.items() if k != "joints"})
    out = tmp_path / "untouched"
    with pytest.raises(RockcutError, match=r"--mechanism joints: method dem \(fake_solver\) cannot model it"):
        runner.run_test(study, "b", "dem", "indentation", "smoke", out, conditions={"joint_spacing_mm": 30.0},
                        mechanisms={"joints": None})
    assert not out.exists() and fake.CALLS["calibrate"] == 0


@pytest.mark.parametrize("pairs,message", [
    (["confining_stress_mpa=-1"], r"--with confining_stress_mpa=-1: out of range: expected a finite number in \[0, 500\] MPa"),
    (["water_state=soaked"], "--with water_state=soaked: expected one of dry, humid, seepage, saturated"),
    (["joint_spacing=30"], "--with joint_spacing: unknown condition column"),
    (["confining_stress_mpa"], "expected COLUMN=VALUE"),
    (["loading_rate_mm_s=fast"], "--with loading_rate_mm_s=fast: expected a finite number"),
])
def test_bad_conditions_are_one_line_errors(pairs, message):
    with pytest.raises(RockcutError, match=message):
        parse_conditions(pairs)


@pytest.mark.parametrize("texts,message", [
    (["damping"], "--mechanism 'damping': unknown mechanism"),
    (["moisture=4"], r"--mechanism moisture=4: exponent: out of range: expected a finite number in \[0, 3\]"),
    (["confinement=2"], "confinement has no parameter"),
    (["rate", "rate=0.1"], "given twice"),
])
def test_bad_mechanisms_are_one_line_errors(texts, message):
    with pytest.raises(RockcutError, match=message):
        parse_mechanisms(texts)


def test_attack_angle_is_refused_naming_the_method(study, fake, tmp_path):
    """Both solvers drive the pick along the top face's normal: a tilted pick in setups.toml used to be validated
    and then dropped. It is refused now, naming the field and the method."""
    folder = tmp_path / "study"
    shutil.copytree(STUDY, folder)
    path = folder / "setups.toml"
    path.write_text(path.read_text().replace("attack_angle_deg = 0.0", "attack_angle_deg = 15.0"))
    from compare.case import load_study
    tilted = load_study(folder)
    with pytest.raises(RockcutError, match=r"indentation.attack_angle_deg = 15: method dem \(fake_solver\) cannot model it"):
        runner.run_test(tilted, "b", "dem", "indentation", "smoke", tmp_path / "x")
    assert fake.CALLS["calibrate"] == 0


def test_declared_set_up_fields_reach_the_solver(study, fake):
    """drop_fraction and min_chip_volume_mm3 go to the solver's IndentationSetup (they used to be read by
    compare only, while each solver kept its own)."""
    folder_cfg = study.test_setup("indentation", "smoke")
    pick, setup, _ = runner.build_inputs(study, fake, "indentation", "smoke")
    assert setup.drop_fraction == folder_cfg["drop_fraction"]
    assert setup.min_chip_volume == pytest.approx(folder_cfg["min_chip_volume_mm3"] * 1e-9)
    assert setup.max_depth == pytest.approx(folder_cfg["max_depth_mm"] * 1e-3)
    assert pick.tip_radius == pytest.approx(study.setups["pick"]["tip_radius_mm"] * 1e-3)


@pytest.mark.parametrize("method", ["dem", "fem"])
def test_the_cut_counts_its_chips_by_the_study_s_rule(study, method):
    """The linear cut's min_chip_volume_mm3 reaches both solvers' LinearCutSetup, so their counts of the cut's chips
    use one rule (it used to be each solver's own default, declared nowhere). Set here to 7 mm3, not the default."""
    import dataclasses
    import demcut
    import femcut
    cut = {**study.setups["linear_cut"], "min_chip_volume_mm3": 7.0}
    changed = dataclasses.replace(study, setups={**study.setups, "linear_cut": cut})
    _, setup, _ = runner.build_inputs(changed, demcut if method == "dem" else femcut, "linear_cut", "smoke",
                                      method=method)
    assert setup.min_chip_volume == pytest.approx(7e-9)
    assert study.test_setup("linear_cut", "smoke")["min_chip_volume_mm3"] == 10.0


def test_a_declared_field_the_solver_cannot_take_is_refused(study, fake, monkeypatch):
    import dataclasses
    lean = dataclasses.make_dataclass("IndentationSetup", [(f.name, f.type, dataclasses.field(default=f.default))
                                                          for f in dataclasses.fields(fake.IndentationSetup)
                                                          if f.name != "drop_fraction"], frozen=True)
    monkeypatch.setattr(fake, "IndentationSetup", lean)
    with pytest.raises(RockcutError, match=r"indentation.drop_fraction: method dem \(fake_solver\) cannot take it"):
        runner.build_inputs(study, fake, "indentation", "smoke", method="dem")


def test_a_femcut_mesh_field_reaches_femcut_and_not_demcut(study):
    """fem_tip_resolution_mm is femcut's (a mesh setting): femcut's set-up takes it, demcut's is built without
    it (it has no such field, and a grain packing has no mesh to refine)."""
    import dataclasses
    import demcut
    import femcut
    levels = {**study.setups["fidelity"]}
    levels["smoke"] = {**levels["smoke"], "indentation": {**levels["smoke"].get("indentation", {}),
                                                          "fem_tip_resolution_mm": 0.5}}
    zoned = dataclasses.replace(study, setups={**study.setups, "fidelity": levels})
    _, fem_setup, _ = runner.build_inputs(zoned, femcut, "indentation", "smoke", method="fem")
    assert fem_setup.tip_resolution == pytest.approx(0.5e-3)
    _, fem_plain, _ = runner.build_inputs(study, femcut, "indentation", "smoke", method="fem")
    assert fem_plain.tip_resolution is None
    _, dem_setup, _ = runner.build_inputs(zoned, demcut, "indentation", "smoke", method="dem")
    assert "tip_resolution" not in {f.name for f in dataclasses.fields(dem_setup)}


def test_fem_crushed_rock_reaches_femcuts_runs_and_their_key(study):
    """[model] fem_crushed_rock = "keeps_pressure" switches femcut's material law for its calibration and runs
    (not demcut's), and changes the input hashes, so nothing made with the other law is reused."""
    import dataclasses
    import femcut
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "fem_crushed_rock": "keeps_pressure"}})
    rock = femcut.Material.from_lab(density=2750.0, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                                    friction_angle_deg=42.5)
    assert runner.run_material(model, "fem", rock).crushed_keeps_pressure
    assert not runner.run_material(study, "fem", rock).crushed_keeps_pressure
    assert runner.run_material(model, "dem", rock) is rock
    assert runner.run_key(model, "b", "fem", "indentation", "smoke") != runner.run_key(study, "b", "fem",
                                                                                        "indentation", "smoke")
    # the law moves the strengths the calibration fits, so the calibration is made with it, and cached apart
    _, _, start = runner.calibration_inputs(model, "b", femcut, "smoke")
    assert start is not None and start.crushed_keeps_pressure
    assert runner.calibration_inputs(without_model(study, "fem_strength_cov"), "b", femcut, "smoke")[2] is None
    assert runner._calibration_key(model, "b", "fem", "smoke", 0, femcut) != \
        runner._calibration_key(study, "b", "fem", "smoke", 0, femcut)


def _refused_in_model(tmp_path, line, message):
    """A copy of the study with `line` added to its [model] is refused on loading, with `message`."""
    from compare.case import load_study
    folder = tmp_path / "study"
    shutil.copytree(STUDY, folder)
    path = folder / "setups.toml"
    key = line.split("=")[0].strip()
    text = "".join(row for row in path.read_text().splitlines(keepends=True) if not row.startswith(f"{key} ="))
    path.write_text(text.replace("[model]\n", f"[model]\n{line}\n"))
    with pytest.raises(RockcutError, match=message):
        load_study(folder)


def test_fem_strength_cov_reaches_femcuts_calibration_and_runs(study, tmp_path):
    """[model] fem_strength_cov sets femcut's heterogeneity in the calibration's start and in the runs (not
    demcut's), apart in the calibration key; a value out of range is refused naming the field and the range."""
    import dataclasses
    import femcut

    def with_cov(value):
        if value is None:                           # the reference case sets one: take it out
            return without_model(study, "fem_strength_cov")
        return dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                            "fem_strength_cov": value}})

    model, uniform = with_cov(0.3), with_cov(None)
    rock = femcut.Material.from_lab(density=2750.0, young=3.1e9, poisson=0.22, bts=4.13e6, cohesion=4.7e6,
                                    friction_angle_deg=42.5)
    assert runner.run_material(model, "fem", rock).strength_cov == 0.3
    assert runner.run_material(uniform, "fem", rock).strength_cov == 0.0
    assert runner.run_material(model, "dem", rock) is rock
    _, _, start = runner.calibration_inputs(model, "b", femcut, "smoke")
    assert start is not None and start.strength_cov == 0.3
    assert runner._calibration_key(model, "b", "fem", "smoke", 0, femcut) != \
        runner._calibration_key(uniform, "b", "fem", "smoke", 0, femcut)
    _refused_in_model(tmp_path, "fem_strength_cov = 1.5",
                      r"field 'model.fem_strength_cov' = 1.5: out of range.*\[0, 1\]")


def test_fem_shear_envelope_reaches_femcuts_calibration(study, tmp_path):
    """[model] fem_shear_envelope = "hoek_brown" gives femcut's calibration start the layer's m = UCS/BTS -
    BTS/UCS (b: 21.35 / 4.13 MPa, m = 4.976), not demcut's, apart in the calibration key; the calibrated material
    carries it into the runs. "mohr_coulomb" switches Material.mohr_coulomb_onset on the same way. Another name
    is refused by name."""
    import dataclasses
    import demcut
    import femcut
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "fem_shear_envelope": "hoek_brown"}})
    _, _, start = runner.calibration_inputs(model, "b", femcut, "smoke")
    assert start.hoek_brown_m == pytest.approx(21.35 / 4.13 - 4.13 / 21.35, rel=1e-12)
    _, _, aD = runner.calibration_inputs(model, "aD", femcut, "smoke")
    assert aD.hoek_brown_m == pytest.approx(144.68 / 8.08 - 8.08 / 144.68, rel=1e-12)
    assert runner.calibration_inputs(without_model(study, "fem_strength_cov"), "b", femcut, "smoke")[2] is None
    dem_start = runner.calibration_inputs(model, "b", demcut, "smoke")[2]
    assert dem_start is None or not hasattr(dem_start, "hoek_brown_m")
    assert runner._calibration_key(model, "b", "fem", "smoke", 0, femcut) != \
        runner._calibration_key(study, "b", "fem", "smoke", 0, femcut)
    calibrated = dataclasses.replace(start, tensile_strength=4.0e6)
    assert runner.run_material(model, "fem", calibrated).hoek_brown_m == start.hoek_brown_m
    mohr = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                         "fem_shear_envelope": "mohr_coulomb"}})
    mc_start = runner.calibration_inputs(mohr, "b", femcut, "smoke")[2]
    assert mc_start.mohr_coulomb_onset and mc_start.hoek_brown_m == 0.0
    assert runner.run_material(mohr, "fem", dataclasses.replace(mc_start, tensile_strength=4.0e6)).mohr_coulomb_onset
    _refused_in_model(tmp_path, 'fem_shear_envelope = "mohr"', r"model.fem_shear_envelope.*mohr")


def test_fem_fragments_reach_femcuts_setups_and_not_demcuts(study):
    """[model] fem_fragments = "faces" sets femcut's fragment search in both tests' set-ups (demcut's have no
    such field), changes the run's key, and a value outside the declared choices is refused by name."""
    import dataclasses
    import demcut
    import femcut
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "fem_fragments": "faces"}})
    for test in ("indentation", "linear_cut"):
        assert runner.build_inputs(model, femcut, test, "smoke", method="fem")[1].fragments_through == "faces"
        assert runner.build_inputs(study, femcut, test, "smoke", method="fem")[1].fragments_through == "nodes"
        dem_setup = runner.build_inputs(model, demcut, test, "smoke", method="dem")[1]
        assert "fragments_through" not in {f.name for f in dataclasses.fields(dem_setup)}
    assert runner.run_key(model, "b", "fem", "indentation", "smoke") != runner.run_key(study, "b", "fem",
                                                                                        "indentation", "smoke")


def test_fem_debris_friction_reaches_femcuts_setups_and_not_demcuts(study, tmp_path):
    """[model] fem_debris_friction keeps femcut's eroded rock as debris in both tests' set-ups (absent: deleted),
    changes the run's key, and a value out of range is refused by name before any work."""
    import dataclasses
    import demcut
    import femcut
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "fem_debris_friction": 0.5}})
    for test in ("indentation", "linear_cut"):
        assert runner.build_inputs(model, femcut, test, "smoke", method="fem")[1].debris_friction == 0.5
        assert runner.build_inputs(study, femcut, test, "smoke", method="fem")[1].debris_friction is None
        dem_setup = runner.build_inputs(model, demcut, test, "smoke", method="dem")[1]
        assert "debris_friction" not in {f.name for f in dataclasses.fields(dem_setup)}
    assert runner.run_key(model, "b", "fem", "indentation", "smoke") != runner.run_key(study, "b", "fem",
                                                                                        "indentation", "smoke")
    _refused_in_model(tmp_path, "fem_debris_friction = 2.5",
                      r"field 'model.fem_debris_friction' = 2.5: out of range.*\[0, 2\]")


def test_dem_damping_reaches_demcuts_setups_and_not_femcuts(study, tmp_path):
    """[model] dem_local_damping and dem_contact_damping reach demcut's two set-ups (absent: 0.7 and 0), not
    femcut's, change the run's key, and a value out of range is refused by name before any work."""
    import dataclasses
    import demcut
    import femcut
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "dem_local_damping": 0.1,
                                                                          "dem_contact_damping": 0.15}})
    for test in ("indentation", "linear_cut"):
        damped = runner.build_inputs(model, demcut, test, "smoke", method="dem")[1]
        plain = runner.build_inputs(study, demcut, test, "smoke", method="dem")[1]
        assert (damped.local_damping, damped.contact_damping) == (0.1, 0.15)
        assert (plain.local_damping, plain.contact_damping) == (0.7, 0.0)
        fem_setup = runner.build_inputs(model, femcut, test, "smoke", method="fem")[1]
        assert "contact_damping" not in {f.name for f in dataclasses.fields(fem_setup)}
        assert fem_setup == runner.build_inputs(study, femcut, test, "smoke", method="fem")[1]
    assert runner.run_key(model, "b", "dem", "indentation", "smoke") != runner.run_key(study, "b", "dem",
                                                                                        "indentation", "smoke")
    _refused_in_model(tmp_path / "zeta", "dem_contact_damping = 0.3",
                      r"field 'model.dem_contact_damping' = 0.3: out of range.*\[0, 0.2\]")
    _refused_in_model(tmp_path / "alpha", "dem_local_damping = 1.0",
                      r"field 'model.dem_local_damping' = 1(.0)?: out of range.*\[0, 0.99\]")


def test_calibration_cache_key_covers_the_resolution(study, fake, tmp_path):
    """Changing fidelity.smoke.resolution_mm used to reuse the calibration made at the old resolution."""
    import dataclasses
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "one", **QUIET)
    assert fake.CALLS["calibrate"] == 1
    levels = {**study.setups["fidelity"], "smoke": {**study.setups["fidelity"]["smoke"], "resolution_mm": 1.5}}
    finer = dataclasses.replace(study, setups={**study.setups, "fidelity": levels})
    runner.run_test(finer, "b", "dem", "indentation", "smoke", tmp_path / "two", **QUIET)
    assert fake.CALLS["calibrate"] == 2
    # and a calibration.json left in the output folder by another resolution is not taken either
    with pytest.raises(RockcutError, match="holds a dem indentation run of layer b .* with other inputs"):
        runner.run_test(finer, "b", "dem", "indentation", "smoke", tmp_path / "one", **QUIET)
    runner.run_test(finer, "b", "dem", "indentation", "smoke", tmp_path / "one", overwrite=True, **QUIET)
    assert json.loads((tmp_path / "one" / "calibration.json").read_text())["resolution_mm"] == 1.5
    assert fake.CALLS["calibrate"] == 2


def test_calibration_cache_key_covers_the_solver_code(study, fake, tmp_path, monkeypatch):
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "one", **QUIET)
    monkeypatch.setattr(runner, "code_fingerprint", lambda module: "another-version")
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "two", **QUIET)
    assert fake.CALLS["calibrate"] == 2


def test_lab_writes_lab_json(study, fake, tmp_path):
    data = runner.run_lab(study, "b", "dem", "triaxial", "smoke", tmp_path / "tri", **QUIET,
                          conditions={"confining_stress_mpa": 10.0})
    saved = json.loads((tmp_path / "tri" / "lab.json").read_text())
    assert saved["confining_stress_mpa"] == 10.0 and saved["peak_mpa"] == pytest.approx(data["peak_mpa"])
    ucs = runner.run_lab(study, "b", "dem", "ucs", "smoke", tmp_path / "ucs", **QUIET)
    assert saved["peak_mpa"] == pytest.approx(ucs["peak_mpa"] + 50.0)          # the stand-in's k = 5
    assert ucs["ucs_mpa"] == ucs["peak_mpa"] and "provenance" in saved
    wet = runner.run_lab(study, "b", "dem", "ucs", "smoke", tmp_path / "wet", **QUIET,
                         conditions={"water_state": "saturated"}, mechanisms={"moisture": None})
    assert wet["ucs_mpa"] / ucs["ucs_mpa"] == pytest.approx(0.77)
    with pytest.raises(RockcutError, match="the ucs test is unconfined"):
        runner.run_lab(study, "b", "dem", "ucs", "smoke", tmp_path / "x", conditions={"confining_stress_mpa": 5.0})


def test_result_carries_provenance(study, fake, tmp_path):
    runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "run", **QUIET)
    for name in ("result.json", "calibration.json"):
        prov = json.loads((tmp_path / "run" / name).read_text())["provenance"]
        for key in ("rockcut_version", "solver_code", "command_line", "input_hash", "started_utc", "finished_utc",
                    "threads"):
            assert key in prov, (name, key)
        assert len(prov["solver_code"]) == 16 and prov["started_utc"] <= prov["finished_utc"]


def test_every_mechanism_is_declared_with_what_it_reads():
    for m in MECHANISMS.values():
        assert set(m.needs) <= set(m.reads)
        if m.theta is not None:
            assert m.theta.low <= m.theta.default <= m.theta.high


def test_docs_inputs_is_written_from_the_declarations():
    from compare.docs_inputs import markdown
    from conftest import ROOT
    assert (ROOT / "docs" / "inputs.md").read_text() == markdown(), \
        "docs/inputs.md is stale: python -m compare.docs_inputs > docs/inputs.md"


def test_every_declared_input_goes_somewhere_known():
    """Each declared input names where it goes; calibration targets are exactly calibrate()'s parameters."""
    import inspect
    import demcut
    from compare.inputs import declared_inputs
    kinds = {"setup", "pick", "calibrate", "start", "condition", "compare", "description", "refused-unless-0",
             "mechanism"}
    targets = set()
    import dataclasses
    import femcut
    solvers = {"fem": femcut, "dem": demcut}
    for where, key, rule in declared_inputs():
        to = rule.to
        if ":" in to:                     # one method's set-up field: that solver must have it
            only, to = to.split(":", 1)
            test = "IndentationSetup" if "indentation" in where else "LinearCutSetup"
            assert to.split(".", 1)[1] in {f.name for f in dataclasses.fields(getattr(solvers[only], test))}, \
                (where, key, rule.to)
        assert to.split(".")[0] in kinds, (where, key, rule.to)
        assert rule.meaning, (where, key)
        if rule.to.startswith("calibrate."):
            targets.add(rule.to.split(".", 1)[1])
    params = inspect.signature(demcut.calibrate).parameters
    lab = {k for k, p in params.items() if p.default is inspect.Parameter.empty and k not in ("resolution", "fidelity")}
    assert targets == lab
    # the one optional lab input, which compare derives from the layer's toughness (runner.lab_targets)
    import femcut
    for solver in (demcut, femcut):
        assert inspect.signature(solver.calibrate).parameters["fracture_energy"].default is None


def test_fem_min_speed_ratio_scales_femcuts_density_by_the_layers_wave_speed(study, tmp_path):
    """[model] fem_min_speed_ratio gives femcut's set-ups the density factor (ratio c / v)^2 of the layer, c =
    sqrt(E / rho) from Table 3, where that exceeds 1, and 1 where the pick is already that fast; demcut's set-ups
    and the runs without the key keep the real density; the key changes the run's key; a ratio out of range is
    refused by name before any work."""
    import dataclasses
    import math
    import demcut
    import femcut
    b = study.layer("b")
    ratio = 0.5 / math.sqrt(b.e_gpa * 1e9 / (b.density_g_cm3 * 1e3))      # layer b at the study's 0.5 m/s
    model = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups.get("model", {}),
                                                                          "fem_min_speed_ratio": ratio}})
    for name, expected in (("b", 1.0), ("aD", (76.24 / 2.76) / (3.10 / 2.75)), ("a", (8.50 / 2.74) / (3.10 / 2.75))):
        lay = study.layer(name)
        setup = runner.build_inputs(model, femcut, "indentation", "smoke", method="fem", layer=lay)[1]
        assert setup.mass_scaling == pytest.approx(expected, rel=1e-9), name
        assert runner.build_inputs(study, femcut, "indentation", "smoke", method="fem", layer=lay)[1].mass_scaling == 1.0
        dem_setup = runner.build_inputs(model, demcut, "indentation", "smoke", method="dem", layer=lay)[1]
        assert dem_setup.mass_scaling == 1.0
    # the linear cut's 1 m/s is twice as far from rest: a layer needs (c / 2 c_b)^2, at least 1
    cut = runner.build_inputs(model, femcut, "linear_cut", "smoke", method="fem", layer=study.layer("aD"))[1]
    assert cut.mass_scaling == pytest.approx((76.24 / 2.76) / (3.10 / 2.75) / 4.0, rel=1e-9)
    assert runner.build_inputs(model, femcut, "linear_cut", "smoke", method="fem",
                               layer=study.layer("b"))[1].mass_scaling == 1.0
    assert runner.run_key(model, "aD", "fem", "indentation", "smoke") != runner.run_key(study, "aD", "fem",
                                                                                         "indentation", "smoke")
    from compare.batch import Job
    from compare.run_cost import run_cost
    job = Job.make("run", str(study.folder), "aD", "fem", "indentation", "smoke")
    assert run_cost(job, model) == pytest.approx(run_cost(job, study) / math.sqrt((76.24 / 2.76) / (3.10 / 2.75)))
    with pytest.raises(ValueError, match="fem_min_speed_ratio.*layer="):
        runner.build_inputs(model, femcut, "indentation", "smoke", method="fem")
    _refused_in_model(tmp_path, "fem_min_speed_ratio = 0.5",
                      r"field 'model.fem_min_speed_ratio' = 0.5: out of range.*\(0, 0.01\]")
