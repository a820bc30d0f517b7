"""rockcut diagnose on the command line: the whole command, its one-line errors, and the femcut smoke run."""
import json
import os
import subprocess
import sys

import pytest

from compare import runner
from compare.cli import main

import fake_solver
from conftest import ROOT, STUDY
from test_compare_diagnose import make_dataset

try:
    import femcut
except ImportError:                   # pragma: no cover - femcut is part of the project
    femcut = None


@pytest.fixture
def fake(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "fake_solver", fake_solver)
    monkeypatch.setitem(runner.METHODS, "dem", "fake_solver")
    monkeypatch.setitem(fake_solver.JOINTS, "form", "decay")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "cache"))
    fake_solver.CALLS["calibrate"] = 0
    return fake_solver


@pytest.fixture
def cluster():
    # an in-process cluster, so that its workers see the stand-in mapped in; the command reaches it by address
    from distributed import Client
    c = Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=":0")
    yield c
    c.close()


def test_the_command_runs_writes_and_resumes_from_the_cache(fake, tmp_path, monkeypatch, cluster, capsys):
    data = make_dataset(tmp_path / "measured.csv", "rate", 0.1, client=cluster)
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
    args = ["diagnose", str(STUDY), str(data), "--method", "dem", "--fidelity", "smoke", "--out", str(tmp_path / "d"),
            "--scheduler", cluster.scheduler.address, "--repeats", "1", "--seed", "2"]
    assert main(args) == 0, capsys.readouterr().err
    rep = json.loads((tmp_path / "d" / "diagnosis.json").read_text())
    assert rep["cause"]["mechanism"] == "rate" and rep["runs"]["baseline"] == 2
    for key in ("screen", "baseline_error", "extended_error", "gain", "gain_p", "detectable_effect", "runs", "wall_s",
                "provenance"):
        assert key in rep
    assert set(rep["cause"]) >= {"covariate", "mechanism", "direction", "theta", "theta_ci95", "p_adjusted"}
    for e in rep["screen"]:
        assert {"covariate", "kind", "testable"} <= set(e)
        assert ("reason" in e) != e["testable"]
        if e["testable"]:
            assert {"effect", "ci95", "p", "p_adjusted"} <= set(e)
    assert (tmp_path / "d" / "diagnosis.html").is_file()
    # again: every run comes from the cache, nothing is run
    assert main(args) == 0
    again = json.loads((tmp_path / "d" / "diagnosis.json").read_text())
    assert again["runs"]["baseline"] == 0 and again["runs"]["extension"] == 0 and again["runs"]["cached"] > 0
    assert again["cause"] == rep["cause"]


def test_a_row_of_an_unknown_layer_is_one_line_before_any_run(fake, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    text = (STUDY / "indentation.csv").read_text().replace("\nb,b-1,", "\nbX,b-1,")
    bad.write_text(text)
    code = main(["diagnose", str(STUDY), str(bad), "--method", "dem", "--out", str(tmp_path / "d"),
                 "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "field 'line" in err and "layer" in err and "bX" in err
    assert fake.CALLS["calibrate"] == 0 and not (tmp_path / "d").exists()


def test_a_property_that_disagrees_with_layers_toml_is_one_line(fake, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text((STUDY / "indentation.csv").read_text().replace("b,b-1,indentation,2.75,21.35",
                                                                    "b,b-1,indentation,2.75,25.00"))
    code = main(["diagnose", str(STUDY), str(bad), "--method", "dem", "--out", str(tmp_path / "d")])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "must equal layers.toml's b.ucs_mpa" in err


def test_an_unreachable_scheduler_is_one_line(fake, tmp_path, capsys, monkeypatch):
    from compare import batch
    monkeypatch.setattr(batch, "CONNECT_TIMEOUT_S", 1)     # the message and the exit, not the 10 s wait
    code = main(["diagnose", str(STUDY), str(STUDY / "indentation.csv"), "--method", "dem", "--out",
                 str(tmp_path / "d"), "--scheduler", "tcp://127.0.0.1:9", "--repeats", "1"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert err.startswith("rockcut: error: --scheduler tcp://127.0.0.1:9: cannot connect within 1 s")


def test_femcut_smoke_diagnosis_names_moisture(tmp_path, monkeypatch, warm_kernels):
    """The whole command with femcut at smoke fidelity: 24 rows of layer b, moisture hidden at theta 2 (at
    theta 1, femcut's smoke indentation answers saturation with a log effect of only -0.16 per unit s against
    12 % noise: the cause was named and theta covered, but out of sample the extension gained nothing, -2 %),
    12 % noise, the unknown distractor columns; the data are made by femcut itself through a local cluster of 2
    workers. The command's own local cluster (--workers 2) is compare.batch.connect's."""
    from distributed import Client, LocalCluster
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "ROCKCUT_CACHE": str(tmp_path / "truth-cache")}
    monkeypatch.setenv("ROCKCUT_CACHE", env["ROCKCUT_CACHE"])
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                           env={"NUMBA_NUM_THREADS": "1"})
    try:
        with Client(cluster) as c:
            data = make_dataset(tmp_path / "measured.csv", "moisture", 2.0, layers=("b",), rows_per_layer=24,
                                client=c, method="fem", fidelity="smoke", known_distractor=False)
    finally:
        cluster.close()
    # the diagnosis runs nothing the truth ran (its own run cache) but reuses the truth's calibration
    import shutil
    shutil.copytree(tmp_path / "truth-cache" / "calibrations", tmp_path / "diag-cache" / "calibrations")
    env["ROCKCUT_CACHE"] = str(tmp_path / "diag-cache")
    r = subprocess.run([sys.executable, "-m", "compare.cli", "diagnose", str(STUDY), str(data), "--method", "fem",
                        "--fidelity", "smoke", "--out", str(tmp_path / "d"), "--workers", "2"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stderr
    rep = json.loads((tmp_path / "d" / "diagnosis.json").read_text())
    assert rep["cause"] is not None and rep["cause"]["covariate"] == "water_state", rep["verdict"]
    assert rep["cause"]["mechanism"] == "moisture"
    lo, hi = rep["cause"]["theta_ci95"]
    assert lo <= 2.0 <= hi
    assert rep["gain"] > 0 and rep["gain_p"] < 0.05
    assert rep["runs"]["baseline"] + rep["runs"]["extension"] <= 15
