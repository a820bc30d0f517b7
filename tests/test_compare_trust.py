"""Trustworthy runs: bad input is a one-line error, nothing finished is lost, resumes are bound to their inputs."""
import json
import os
import shutil
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from compare import runner
from compare.case import load_study
from compare.errors import CaseError, RockcutError

from conftest import ROOT, STUDY

QUIET = dict(log=lambda *a: None)


@pytest.fixture
def fake(fake, monkeypatch):
    from compare import runner
    monkeypatch.setitem(runner.METHODS, "fem", "fake_solver")       # the stand-in answers for both methods
    return fake


def _copy(tmp_path):
    folder = tmp_path / "study"
    shutil.copytree(STUDY, folder)
    return folder


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


# ------------------------------------------------------------------ the output folder
def test_a_run_never_writes_into_a_folder_holding_another(study, fake, tmp_path):
    out = tmp_path / "run"
    runner.run_test(study, "b", "fem", "indentation", "smoke", out, **QUIET)
    (out / "femcut_00_0.50mm.vtu").write_text("a snapshot of the fem run")
    before = _snapshot(out)
    for other in (dict(method="dem", test="indentation"), dict(method="fem", test="linear_cut"),
                  dict(method="fem", test="indentation", seed=3)):
        args = {"layer": "b", "fidelity": "smoke", **other}
        with pytest.raises(RockcutError, match=r"--out .*: holds a fem indentation run of layer b \(smoke, seed 0\), "
                                               r"with other inputs: .*--overwrite"):
            runner.run_test(study, args.pop("layer"), args.pop("method"), args.pop("test"), args.pop("fidelity"),
                            out, **args, **QUIET)
        assert _snapshot(out) == before
    runner.run_test(study, "b", "dem", "indentation", "smoke", out, overwrite=True, **QUIET)
    assert json.loads((out / "result.json").read_text())["method"] == "dem"
    assert not (out / "femcut_00_0.50mm.vtu").exists()        # no mixing of the two methods' snapshots


def test_the_same_finished_run_is_not_run_again(study, fake, tmp_path):
    out = tmp_path / "run"
    first = runner.run_test(study, "b", "dem", "indentation", "smoke", out, **QUIET)
    before = _snapshot(out)
    lines = []
    again = runner.run_test(study, "b", "dem", "indentation", "smoke", out, log=lines.append)
    assert again["input_hash"] == first["input_hash"] and _snapshot(out) == before
    assert any("nothing to do" in ln for ln in lines)


def test_resume_with_other_inputs_is_refused(study, fake, tmp_path):
    """A demcut run resumed with --velocity 0.25 after a start at 0.5 used to run on, labelled 0.25."""
    fake.INTERRUPT_AT["step"] = 300
    out = tmp_path / "cut"
    runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, **QUIET)
    (out / "checkpoint.npz").write_bytes(_valid_npz(tmp_path))
    fake.INTERRUPT_AT["step"] = None
    with pytest.raises(RockcutError, match=r"--resume: the checkpoint in .* belongs to a dem linear_cut run of layer b"):
        runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, velocity=0.25, resume=True, **QUIET)
    with pytest.raises(RockcutError, match="holds this run, interrupted: --resume continues it"):
        runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, **QUIET)
    resumed = runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, resume=True, **QUIET)
    assert resumed["interrupted"] is False


def _valid_npz(tmp_path):
    import numpy as np
    path = tmp_path / "valid.npz"
    np.savez(path, key=np.array("k"), x=np.arange(3))
    return path.read_bytes()


@pytest.mark.parametrize("content", [b"not a checkpoint at all", "truncated"])
def test_a_corrupt_checkpoint_is_a_one_line_error(study, fake, tmp_path, content):
    fake.INTERRUPT_AT["step"] = 300
    out = tmp_path / "cut"
    runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, **QUIET)
    good = _valid_npz(tmp_path)
    (out / "checkpoint.npz").write_bytes(good[: len(good) // 2] if content == "truncated" else content)
    with pytest.raises(RockcutError, match=r"--resume: .*checkpoint.npz (is not a checkpoint|is corrupt)"):
        runner.run_test(study, "b", "dem", "linear_cut", "smoke", out, resume=True, **QUIET)


# ------------------------------------------------------------------ writing files
def test_json_through_a_symlink_writes_its_target(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    runner.write_json(link, {"a": 1}, "--json")
    assert link.is_symlink() and json.loads(target.read_text()) == {"a": 1}


def test_a_non_regular_file_is_refused(tmp_path):
    with pytest.raises(RockcutError, match=r"--json /dev/null: not a regular file"):
        runner.write_json("/dev/null", {"a": 1}, "--json")
    with pytest.raises(RockcutError, match="not a regular file"):
        runner.write_json(tmp_path, {"a": 1}, "--json")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder anyway")
def test_a_write_failure_names_the_option_and_leaves_no_temporary(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(RockcutError, match=r"--json .*out.json: cannot write: Permission denied"):
            runner.write_json(ro / "out.json", {"a": 1}, "--json")
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o700)


def test_a_failed_write_leaves_no_temporary(tmp_path, monkeypatch):
    """Disk full (or any OSError) during the write: the option's path is named, no temporary file is left."""
    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(runner.json, "dump", full)
    with pytest.raises(RockcutError, match=r"--out .*result.json: cannot write: No space left on device"):
        runner.write_json(tmp_path / "result.json", {"a": 1})
    assert list(tmp_path.iterdir()) == []


def test_two_threads_writing_one_file_at_once_both_succeed(tmp_path):
    """Two threads of one Dask worker can calibrate the same layer at once and write the same cache entry.
    The barrier holds both inside their write, so each has opened its temporary before either renames."""
    import threading
    both_open = threading.Barrier(2, timeout=10)
    errors = []

    def write(fh):
        both_open.wait()
        fh.write("{}\n")

    def writer():
        try:
            runner._atomic_write(tmp_path / "entry.json", write, "--out")
        except Exception as exc:      # noqa: BLE001 -- the test reports whatever a writer raised
            errors.append(exc)
    threads = [threading.Thread(target=writer) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert [p.name for p in tmp_path.iterdir()] == ["entry.json"]
    assert (tmp_path / "entry.json").stat().st_mode & 0o777 == 0o666 & ~runner._UMASK


def test_an_interrupted_write_leaves_the_target_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "result.json"
    target.write_text('{"kept": 1}\n')

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(runner.json, "dump", interrupted)
    with pytest.raises(KeyboardInterrupt):
        runner.write_json(target, {"a": 1})
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"] and json.loads(target.read_text()) == {"kept": 1}


# ------------------------------------------------------------------ what must be printed
def test_missing_chip_and_calibration_miss_are_printed(study, fake, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(fake, "calibrate", lambda **kw: fake.Calibration(
        fake.Material(1.0, kw["young"]), {"ucs": 0.896 * kw["ucs"], "bts": kw["bts"], "young": kw["young"]}))
    original = fake.run_indentation

    def no_chip(*args, **kwargs):
        res = original(*args, **kwargs)
        res.force_cutting[:] = 1e5 * res.displacement       # rising to the end: no drop, no chip
        res.cut_volume[:] = 0.0
        return res
    monkeypatch.setattr(fake, "run_indentation", no_chip)
    summary = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "run", **QUIET)
    err = capsys.readouterr().err
    assert "warning: the dem calibration of layer b is outside its 10% tolerance (UCS -10.4%)" in err
    assert "warning: no chip separated within the test's depth (2 mm)" in err
    assert len(summary["warnings"]) == 2


def test_a_calibration_that_is_not_a_model_of_the_rock_is_marked_and_printed(study, fake, tmp_path, monkeypatch,
                                                                            capsys):
    """A solver's `problems` (a fit that meets its targets for a reason that is not the rock's) mark the
    calibration outside its tolerance, in calibration.json and the run's warnings."""
    problem = "the Brazilian disc's elements spend 6.6 x the fracture energy"

    def calibrate(**kw):
        cal = fake.Calibration(fake.Material(1.0, kw["young"]), {"ucs": kw["ucs"], "bts": kw["bts"], "young": kw["young"]})
        cal.problems = (problem,)
        return cal
    monkeypatch.setattr(fake, "calibrate", calibrate)
    summary = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "run", **QUIET)
    cal = json.loads((tmp_path / "run" / "calibration.json").read_text())
    assert cal["within_tolerance"] is False and cal["problems"] == [problem]
    assert all(abs(v) < 1e-12 for v in cal["rel_error"].values())
    err = capsys.readouterr().err
    assert f"warning: the dem calibration of layer b is not a model of the rock: {problem}" in err
    assert f"the calibration this run used is not a model of the rock: {problem}" in summary["warnings"]
    assert summary["calibration"]["problems"] == [problem]


# ------------------------------------------------------------------ reading study files
def test_latin1_byte_in_layers_toml_is_named(tmp_path):
    folder = _copy(tmp_path)
    path = folder / "layers.toml"
    path.write_bytes(path.read_bytes().replace(b'lithology = "Dolomitic', b'lithology = "Dolomitic \xe9', 1))
    with pytest.raises(CaseError, match=r"layers.toml: field 'line \d+' = 'byte 0xe9': not UTF-8"):
        load_study(folder)


def test_cp1252_byte_in_csv_is_named(tmp_path):
    folder = _copy(tmp_path)
    path = folder / "indentation.csv"
    path.write_bytes(path.read_bytes().replace(b"Very dense", b"Very dense \x96", 1))
    with pytest.raises(CaseError, match=r"indentation.csv: field 'line 4' = 'byte 0x96': not UTF-8"):
        load_study(folder)


def test_bom_and_semicolons_are_read(tmp_path):
    folder = _copy(tmp_path)
    path = folder / "indentation.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    path.write_bytes(b"\xef\xbb\xbf" + "\n".join(ln.replace(",", ";") for ln in lines).encode() + b"\n")
    study = load_study(folder)
    assert len(study.specimens) == 25 and study.specimens[0].fmax_kn == 2.41


def test_header_only_csv_is_named(tmp_path):
    folder = _copy(tmp_path)
    path = folder / "indentation.csv"
    header = next(ln for ln in path.read_text().splitlines() if ln.startswith("layer,"))
    path.write_text(header + "\n")
    with pytest.raises(CaseError, match="a header and no specimen rows"):
        load_study(folder)


def test_layer_without_specimens_and_single_specimen_are_reported_plainly(tmp_path):
    from compare.study import format_table, study_report
    folder = _copy(tmp_path)
    path = folder / "indentation.csv"
    keep = [ln for ln in path.read_text().splitlines() if not ln.startswith(("aD,", "a,a-2", "a,a-3", "a,a-4", "a,a-5"))]
    path.write_text("\n".join(keep) + "\n")
    study = load_study(folder)
    text = format_table(study_report(study), [])
    a = next(ln for ln in text.splitlines() if ln.startswith("a "))
    ad = next(ln for ln in text.splitlines() if ln.startswith("aD "))
    assert "n=1, no CI" in a and "nan" not in a
    assert "no specimens" in ad and "nan" not in ad


def test_bad_thread_count_is_one_line(tmp_path):
    env = {**os.environ, "NUMBA_NUM_THREADS": "0", "ROCKCUT_CACHE": str(tmp_path)}
    r = subprocess.run([sys.executable, "-m", "compare.cli", "run", str(STUDY), "--layer", "b", "--method", "fem",
                        "--test", "indentation", "--out", str(tmp_path / "x")], cwd=ROOT, capture_output=True,
                       text=True, env=env, timeout=120)
    assert r.returncode == 1 and r.stderr.strip() == (
        f"rockcut: error: NUMBA_NUM_THREADS='0': expected an integer in [1, {os.cpu_count()}] (this machine's cores)")


@pytest.mark.parametrize("args,word", [(["--methods", "dem,xyz"], "--methods 'dem,xyz'"), (["--seed", "-1"], "--seed"),
                                       (["--layers", "q"], "'q'"), (["--fidelity", "fine"], "--fidelity")])
def test_case_script_bad_arguments_are_one_line(tmp_path, args, word):
    r = subprocess.run([sys.executable, str(STUDY / "walkthrough.py"), *args, "--out", str(tmp_path / "out")], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and "Traceback" not in r.stderr and word in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()                 # refused before any work


# ------------------------------------------------------------------ fuzz: a named error, never a traceback
CELL = st.one_of(st.text(max_size=6), st.sampled_from(["nan", "inf", "-inf", "1e308", "1e999", "-0", "", "b", "2.41"]))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(encoding=st.sampled_from(["utf-8", "utf-8-sig", "latin-1", "cp1252", "utf-16"]),
       delimiter=st.sampled_from([",", ";", "\t"]), rows=st.integers(0, 3), duplicate=st.booleans(),
       cells=st.lists(st.tuples(st.integers(0, 21), CELL), max_size=4))
def test_fuzz_measured_csv(tmp_path, encoding, delimiter, rows, duplicate, cells):
    folder = tmp_path / "fz"
    if not folder.exists():
        shutil.copytree(STUDY, folder)
    path = folder / "indentation.csv"
    lines = [ln for ln in (STUDY / "indentation.csv").read_text().splitlines() if not ln.startswith("#")]
    body = lines[1:1 + rows] + (lines[1:2] if duplicate else [])
    grid = [ln.split(",") for ln in [lines[0], *body]]
    for col, value in cells:
        if len(grid) > 1:
            grid[1 + col % (len(grid) - 1)][col] = value.replace(",", "").replace(";", "").replace("\t", "")
    text = "\n".join(delimiter.join(r) for r in grid) + "\n"
    try:
        path.write_bytes(text.encode(encoding))
    except UnicodeEncodeError:
        return
    try:
        load_study(folder)
    except CaseError as exc:
        assert "\n" not in str(exc) and "indentation.csv" in str(exc)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from(["ucs_mpa", "bts_mpa", "e_gpa", "poisson", "published_class", "water_state",
                            "density_g_cm3", "published_se_kwh_m"]),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 30, 10 ** 30),
                       st.text(max_size=5).map(lambda t: json.dumps(t)), st.just("[1, 2]"), st.just("{a = 1}")),
       encoding=st.sampled_from(["utf-8", "utf-8-sig", "latin-1", "utf-16"]))
def test_fuzz_layers_toml(tmp_path, key, value, encoding):
    folder = tmp_path / "fz"
    if not folder.exists():
        shutil.copytree(STUDY, folder)
    text = (STUDY / "layers.toml").read_text()
    if isinstance(value, float):
        value = {float("inf"): "inf", float("-inf"): "-inf"}.get(value, "nan" if value != value else repr(value))
    text = text.replace("[layers.b]\n", f"[layers.b]\n{key} = {value}\n", 1)
    try:
        (folder / "layers.toml").write_bytes(text.encode(encoding))
    except UnicodeEncodeError:
        return
    try:
        load_study(folder)
    except CaseError as exc:
        assert "\n" not in str(exc).strip() or "<syntax>" in str(exc)
        assert "layers.toml" in str(exc)


# ------------------------------------------------------------------ the user's own data
def test_init_writes_a_study_that_study_accepts(tmp_path):
    from compare.cli import main
    target = tmp_path / "mine"
    assert main(["init", str(target)]) == 0
    study = load_study(target)
    assert list(study.layers) == ["L1"] and len(study.specimens) == 3
    assert main(["study", str(target)]) == 0
    assert main(["init", str(target)]) == 1               # never writes over a study


def test_lab_tests_are_reduced_by_eq_1_to_4(tmp_path):
    import math
    from compare.lab_tests import reduction_report
    folder = _copy(tmp_path)
    area = math.pi * 0.025 ** 2
    c, phi = 4.70, 42.52                                    # layer b's (c, phi): sigma1 = sigma0 + k sigma3
    s = math.sin(math.radians(phi))
    k, sigma0 = (1 + s) / (1 - s), 2 * c * math.cos(math.radians(phi)) / (1 - s)
    rows = ["layer,specimen,test,diameter_mm,height_mm,peak_load_kn,confining_stress_mpa",
            f"b,U1,ucs,50,100,{21.0e6 * area / 1e3:.4f},", f"b,U2,ucs,50,100,{21.7e6 * area / 1e3:.4f},",
            f"b,B1,bts,50,25,{4.13e6 * math.pi * 0.05 * 0.025 / 2 / 1e3:.4f},"]
    rows += [f"b,T{i},triaxial,50,100,{(sigma0 + k * s3) * 1e6 * area / 1e3:.5f},{s3}" for i, s3 in enumerate((2, 5, 10))]
    (folder / "lab_tests.csv").write_text("\n".join(rows) + "\n")
    rep = reduction_report(load_study(folder))
    b = rep["b"]
    assert b["ucs_mpa"]["reduced"] == pytest.approx(21.35, rel=1e-4)
    assert b["bts_mpa"]["reduced"] == pytest.approx(4.13, rel=1e-4) and b["bts_mpa"]["rel"] == pytest.approx(0, abs=1e-4)
    assert b["friction_angle_deg"]["reduced"] == pytest.approx(42.52, abs=1e-3)
    assert b["cohesion_mpa"]["reduced"] == pytest.approx(4.70, rel=1e-4)
    assert rep["a"]["counts"] == {"n_ucs": 0, "n_bts": 0, "n_triaxial": 0}


def test_lab_tests_bad_row_is_named(tmp_path):
    folder = _copy(tmp_path)
    (folder / "lab_tests.csv").write_text("layer,specimen,test,diameter_mm,height_mm,peak_load_kn,confining_stress_mpa\n"
                                          "b,T1,triaxial,50,100,40,\n")
    from compare.lab_tests import reduction_report
    with pytest.raises(CaseError, match=r"lab_tests.csv: field 'line 2.confining_stress_mpa' = None: missing"):
        reduction_report(load_study(folder))


def test_energy_balance_off_by_more_than_2_percent_is_printed(study, fake, tmp_path, monkeypatch, capsys):
    """demcut reports its relative error; for femcut's elastic runs compare forms the balance itself (work =
    stored + kinetic + penalty + damping + friction when nothing breaks)."""
    original = fake.run_indentation

    def leaky(*args, **kwargs):
        res = original(*args, **kwargs)
        res.info = {"energy": {"work_pick": 1.0, "work_supports": 0.0, "stored": 0.9, "kinetic": 0.02,
                               "penalty": 0.0, "damping": 0.03, "friction": 0.0}}
        return res
    monkeypatch.setattr(fake, "run_indentation", leaky)
    summary = runner.run_test(study, "b", "dem", "indentation", "smoke", tmp_path / "el", elastic=True, **QUIET)
    assert any("energy balance is off by +5.0%" in w for w in summary["warnings"])
    assert "warning: the energy balance is off by +5.0%" in capsys.readouterr().err
