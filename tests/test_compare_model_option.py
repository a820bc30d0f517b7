"""`--model KEY=VALUE`: setups.toml's [model] switches replaced for one command, checked as the file's are,
recorded in what the command writes, and carried by a batch's jobs to the workers."""
import hashlib
import json

import pytest

from compare import batch, cli, runner
from compare.case import parse_model, with_model, without_model
from compare.errors import RockcutError
from compare.inputs import MODEL_FIELDS

from conftest import STUDY


def _digest(folder):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.mark.parametrize("text, message", [
    ("dem_bond=flat_joint", "--model dem_bond: unknown key (did you mean 'dem_bonds'?)"),
    ("dem_bonds=flat", "--model dem_bonds=flat: expected one of brittle, softening, flat_joint"),
    ("dem_grain_friction=5", "--model dem_grain_friction=5: out of range: expected a finite number in [0, 2]"),
    ("dem_grain_friction=rough", "--model dem_grain_friction=rough: expected a finite number in [0, 2]"),
    ("dem_bonds", "--model 'dem_bonds': expected KEY=VALUE"),
])
def test_a_bad_switch_is_refused_with_one_line_naming_it(text, message):
    with pytest.raises(RockcutError) as err:
        parse_model([text])
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_a_switch_given_twice_is_refused():
    with pytest.raises(RockcutError, match="--model dem_bonds: given twice"):
        parse_model(["dem_bonds=flat_joint", "dem_bonds=brittle"])


def test_every_switch_names_the_method_it_belongs_to():
    # the command line refuses a switch of a method the command does not run by this prefix
    assert all(key.split("_", 1)[0] in runner.METHODS for key in MODEL_FIELDS)


def test_switches_are_merged_over_the_study_and_checked_together(study):
    flat = with_model(study, parse_model(["dem_bonds=flat_joint", "dem_slit_fraction=0.2"]))
    assert flat.setups["model"]["dem_bonds"] == "flat_joint" and flat.setups["model"]["dem_slit_fraction"] == 0.2
    assert flat.model_overrides == (("dem_bonds", "flat_joint"), ("dem_slit_fraction", 0.2))
    assert study.setups["model"]["dem_bonds"] == "brittle" and study.model_overrides == ()
    assert with_model(study, {}) is study
    # the rule that ties slits to flat joints holds across the file and the command line
    with pytest.raises(RockcutError, match="--model: model.dem_slit_fraction = 0.2: only flat-joint bonds have slits"):
        with_model(study, {"dem_slit_fraction": 0.2})


def test_a_switch_reaches_the_calibration_as_the_files_does(study):
    import dataclasses
    import demcut
    flat = with_model(study, {"dem_bonds": "flat_joint"})
    in_file = dataclasses.replace(study, setups={**study.setups, "model": {**study.setups["model"],
                                                                          "dem_bonds": "flat_joint"}})
    assert runner.calibration_inputs(flat, "b", demcut, "smoke") == runner.calibration_inputs(in_file, "b", demcut,
                                                                                               "smoke")
    assert runner.calibration_inputs(flat, "b", demcut, "smoke")[2].bond_law == "flat_joint"


def test_the_run_records_its_switches_and_hashes_them(study, fake, tmp_path):
    plain = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "plain", log=lambda *a: None)
    flat = runner.run_test(with_model(study, {"dem_bonds": "flat_joint"}), "b", "dem", "indentation", "smoke",
                           tmp_path / "flat", log=lambda *a: None)
    written = json.loads((tmp_path / "flat" / "result.json").read_text())
    assert written["model"]["dem_bonds"] == "flat_joint" and plain["model"]["dem_bonds"] == "brittle"
    assert flat["input_hash"] != plain["input_hash"]


def test_the_command_line_takes_model_and_leaves_the_study_unchanged(fake, tmp_path, capsys):
    before = _digest(STUDY)
    out = tmp_path / "run"
    assert cli.main(["run", str(STUDY), "--layer", "b", "--method", "dem", "--test", "indentation", "--out", str(out),
                     "--model", "dem_bonds=flat_joint"]) == 0
    assert json.loads((out / "result.json").read_text())["model"]["dem_bonds"] == "flat_joint"
    capsys.readouterr()
    # a femcut switch on a demcut run would change nothing: refused before any work, one line
    assert cli.main(["run", str(STUDY), "--layer", "b", "--method", "dem", "--test", "indentation",
                     "--out", str(tmp_path / "other"), "--model", "fem_fragments=faces"]) == 1
    err = capsys.readouterr().err
    assert err == "rockcut: error: --model fem_fragments: a switch of method fem, and this command runs dem only\n"
    assert not (tmp_path / "other").exists()
    assert _digest(STUDY) == before


@pytest.fixture
def client():
    from distributed import Client
    c = Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=":0")
    yield c
    c.close()


def test_a_batch_carries_the_switches_to_its_workers(study, fake, client):
    flat = with_model(study, {"dem_bonds": "flat_joint"})
    jobs = [batch.Job.make("run", STUDY, "b", "dem", "indentation", "smoke", model=s.model_overrides)
            for s in (study, flat)]
    assert batch.job_key(jobs[0]) != batch.job_key(jobs[1])
    assert batch.job_study(jobs[1]).setups["model"]["dem_bonds"] == "flat_joint"
    results, stats = batch.run_batch(jobs, client=client, progress=False)
    assert stats["runs"] == 2 and stats["failed"] == 0
    assert [r["result"]["model"]["dem_bonds"] for r in results] == ["brittle", "flat_joint"]
    assert [r["result"]["input_hash"] for r in results] == [runner.run_key(s, "b", "dem", "indentation", "smoke")
                                                             for s in (study, flat)]


def test_one_shared_toughness_reaches_femcut_only_and_a_layers_own_wins(study):
    """[model] fem_toughness_mpa_m05: one K_Ic for every layer without its own, in femcut's fracture energy
    K_Ic^2 (1 - nu^2) / E; demcut's softening bonds keep the BTS estimate."""
    import dataclasses

    import demcut
    import femcut
    # the reference case sets one (0.625); start from the study without it, where the BTS estimate holds
    study = without_model(study, "fem_toughness_mpa_m05")
    shared = with_model(study, {"fem_toughness_mpa_m05": 0.6})
    lay = study.layer("a")
    g = lambda kic: (kic * 1e6) ** 2 * (1.0 - lay.properties["poisson"] ** 2) / (lay.e_gpa * 1e9)
    fem = runner.calibration_inputs(shared, "a", femcut, "coarse")[0]["fracture_energy"]
    assert fem == pytest.approx(g(0.6), rel=1e-12)
    assert runner.calibration_inputs(study, "a", femcut, "coarse")[0]["fracture_energy"] == \
        pytest.approx(g(0.145 * lay.bts_mpa), rel=1e-12)
    soft = with_model(study, {"fem_toughness_mpa_m05": 0.6, "dem_bonds": "softening"})
    assert runner.calibration_inputs(soft, "a", demcut, "coarse")[0]["fracture_energy"] == \
        pytest.approx(g(0.145 * lay.bts_mpa), rel=1e-12)
    # a layer's own toughness wins over the shared one
    own = dataclasses.replace(lay, properties={**lay.properties, "fracture_toughness_mpa_m05": 1.2})
    mixed = dataclasses.replace(shared, layers={**shared.layers, "a": own})
    assert runner.calibration_inputs(mixed, "a", femcut, "coarse")[0]["fracture_energy"] == pytest.approx(g(1.2))
    # and the calibration cache tells the toughnesses apart
    keys = {runner._calibration_key(s, "a", "fem", "coarse", 0, femcut)[1] for s in (study, shared, mixed)}
    assert len(keys) == 3
    with pytest.raises(RockcutError, match=r"--model fem_toughness_mpa_m05=0: out of range"):
        parse_model(["fem_toughness_mpa_m05=0"])
