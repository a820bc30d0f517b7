"""rockcut diagnose: hidden effects are found, named and fitted; a dataset with none gives no cause.

Synthetic measured datasets are made with the project's own solver (here the stand-in, tests/fake_solver.py;
`make_dataset` runs any method), each with one mechanism switched on at a known theta, a bias per layer (the base
model's calibration error), random distractor columns (a numeric and a categorical column the project has never
seen, and a known condition varying at random with no effect) and lognormal noise with a CV of 12 %.
"""
import csv
import html
import json
import math
import sys

import numpy as np
import pytest

from compare import batch, runner
from compare.diagnose import diagnose

import fake_solver
from conftest import STUDY

CV = 0.12
SIGMA = math.sqrt(math.log(1 + CV ** 2))
HEADER = ["layer", "specimen", "test", "specimen_mm", "tip_angle_deg", "edge_distance_mm", "attack_angle_deg",
          "water_state", "confining_stress_mpa", "joint_spacing_mm", "tip_radius_mm", "loading_rate_mm_s",
          "humidity_pct", "operator", "fmax_kn"]
LEVELS = {"confinement": ("confining_stress_mpa", [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]),
          "moisture": ("water_state", ["dry", "humid", "seepage", "saturated"]),
          "joints": ("joint_spacing_mm", [None, 20.0, 30.0, 50.0, 80.0, 150.0]),
          "wear": ("tip_radius_mm", [0.5, 1.0, 1.5, 2.0]),
          "rate": ("loading_rate_mm_s", [0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]),
          None: (None, [None])}
TRUE_THETA = {"confinement": None, "moisture": 0.75, "joints": 15.0, "wear": 1.0, "rate": 0.1}
BIAS = {"b": 1.15, "bD": 0.85, "a": 1.0}


def make_dataset(path, mechanism, theta, *, layers=("b", "bD"), rows_per_layer=12, seed=1, client=None,
                 method="dem", fidelity="smoke", known_distractor=True, run_seeds=(0,)):
    """Write a measured CSV whose forces the solver makes with `mechanism` on at `theta` (None: no effect).
    `known_distractor`: also vary a known condition at random, with no effect (tip radius or confinement).
    `run_seeds`: the seeds the rows are run at (their packing, their joints' positions), cycled so that each level
    meets several."""
    rng = np.random.default_rng(seed)
    column, levels = LEVELS[mechanism]
    rows = []
    for lay in layers:
        for k in range(rows_per_layer):
            row = {"layer": lay, "specimen": f"{lay}-{k + 1}", "test": "indentation", "specimen_mm": 60.0,
                   "tip_angle_deg": 80.0, "edge_distance_mm": 9.0, "attack_angle_deg": 0.0, "water_state": "dry",
                   "confining_stress_mpa": None, "joint_spacing_mm": None, "tip_radius_mm": None,
                   "loading_rate_mm_s": None,
                   "humidity_pct": round(float(rng.uniform(30, 90)), 1),            # never seen: numeric
                   "operator": str(rng.choice(["ann", "bo", "cy"]))}                  # never seen: categorical
            # a known condition varying at random, with no effect in the data
            if not known_distractor:
                pass
            elif mechanism in ("wear", "rate"):
                row["confining_stress_mpa"] = float(rng.choice([0.0, 1.0, 2.0]))
            else:
                row["tip_radius_mm"] = float(rng.choice([0.5, 0.8]))
            if column is not None:
                row[column] = levels[k % len(levels)]
            # the seed steps on once per pass over the levels: each level meets several seeds
            row["_seed"] = run_seeds[(k + k // len(levels)) % len(run_seeds)]
            rows.append(row)
    jobs = []
    for row in rows:
        cond = {} if column is None or row[column] is None else {column: row[column]}
        mech = {} if not cond else {mechanism: theta}
        jobs.append(batch.Job.make("run", STUDY, row["layer"], method, "indentation", fidelity, conditions=cond,
                                   mechanisms=mech, seed=row["_seed"]))
    results, _ = batch.run_batch(jobs, client=client, progress=False)
    for row, res in zip(rows, results):
        f = res["result"]["fmax_kn"] * BIAS[row["layer"]] * math.exp(rng.normal(0.0, SIGMA))
        row["fmax_kn"] = round(f, 4)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEADER)
        for row in rows:
            w.writerow(["" if row[h] is None else row[h] for h in HEADER])
    return path


@pytest.fixture
def fake(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "fake_solver", fake_solver)
    monkeypatch.setitem(runner.METHODS, "dem", "fake_solver")
    monkeypatch.setitem(fake_solver.JOINTS, "form", "decay")     # the monotone joint form (fake_solver.py)
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "truth-cache"))
    fake_solver.INTERRUPT_AT["step"] = None
    return fake_solver


@pytest.fixture(scope="module")
def client():
    from distributed import Client
    c = Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=":0")
    yield c
    c.close()


def run_diagnosis(tmp_path, monkeypatch, client, mechanism, seed=1, **kw):
    data = make_dataset(tmp_path / "measured.csv", mechanism, TRUE_THETA.get(mechanism), seed=seed, client=client)
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))        # the truth's runs are not reused
    return diagnose(STUDY, data, "dem", "smoke", tmp_path / "out", client=client, progress=False, repeats=1,
                    seed=seed, log=lambda *a: None, **kw)


@pytest.mark.parametrize("mechanism", ["confinement", "moisture", "joints", "wear", "rate"])
def test_a_hidden_mechanism_is_named_fitted_and_gains(fake, tmp_path, monkeypatch, client, mechanism):
    files = mechanism == "moisture"                       # the files are checked once (plots take seconds)
    rep = run_diagnosis(tmp_path, monkeypatch, client, mechanism, write=files)
    cause = rep["cause"]
    column = LEVELS[mechanism][0]
    assert cause is not None, rep["verdict"]
    assert cause["covariate"] == column and cause["mechanism"] == mechanism, rep["verdict"]
    truth = TRUE_THETA[mechanism]
    if truth is not None:
        lo, hi = cause["theta_ci95"]
        assert lo <= truth <= hi, (cause["theta"], cause["theta_ci95"])
    else:
        lam = rep["extension"]["scale"]
        assert lam["ci95"][0] <= 1.0 <= lam["ci95"][1]
    assert rep["gain"] > 0 and rep["gain_p"] < 0.05, (rep["gain"], rep["gain_p"])
    assert rep["runs"]["baseline"] == 2                                         # one per layer
    if not files:
        return
    saved = json.loads((tmp_path / "out" / "diagnosis.json").read_text())
    assert saved["cause"]["mechanism"] == mechanism
    page = (tmp_path / "out" / "diagnosis.html").read_text()
    assert html.escape(rep["verdict"]) in page and page.count("data:image/png;base64,") >= 3


def test_a_null_dataset_gives_no_cause_and_the_detectable_effect(fake, tmp_path, monkeypatch, client):
    rep = run_diagnosis(tmp_path, monkeypatch, client, None, seed=3, write=False)
    assert rep["cause"] is None, rep["verdict"]
    assert rep["verdict"].startswith("No cause")
    d = rep["detectable_effect"]["by_column"]
    assert "tip_radius_mm" in d and "humidity_pct" in d
    assert d["tip_radius_mm"]["slope"] > 0 and d["tip_radius_mm"]["slope_simulated"] >= 0.5 * d["tip_radius_mm"]["slope"]
    assert rep["runs"]["baseline"] == 2


def test_the_reference_data_gives_untestable_columns_and_the_per_layer_misfit(fake, tmp_path, monkeypatch, client):
    rep = diagnose(STUDY, STUDY / "indentation.csv", "dem", "smoke", tmp_path / "out", client=client, progress=False,
                   repeats=1, log=lambda *a: None)
    assert rep["cause"] is None and rep["layers"] == ["bU", "b", "bD", "a", "aD"]
    by = {e["covariate"]: e for e in rep["screen"]}
    for name in ("water_state", "joint_spacing_mm", "joint_spacing_level", "confining_stress_mpa", "specimen_mm"):
        assert not by[name]["testable"] and by[name]["reason"].startswith("constant within layers: untestable"), name
    for name in ("tip_radius_mm", "loading_rate_mm_s"):
        assert by[name]["reason"].startswith("mostly missing")
    assert "untestable" in rep["verdict"] and rep["verdict"].startswith("No cause")
    assert rep["runs"]["baseline"] == 5 and rep["runs"]["extension"] == 0
    assert rep["gain"] == 0.0 and rep["gain_p"] is None
    assert rep["detectable_effect"]["by_column"] == {}
    b = next(p for p in rep["per_layer"] if p["layer"] == "b")
    assert b["n"] == 5 and b["measured_mean_kn"] == pytest.approx(1.468)
    lo, hi = b["measured_ci95_kn"]
    assert b["outside_ci"] == (not lo <= b["predicted_kn"] <= hi)


def test_a_column_confounded_with_the_cause_is_reported_not_guessed(fake, tmp_path, monkeypatch, client):
    data = make_dataset(tmp_path / "measured.csv", "confinement", None, client=client)
    lines = data.read_text().splitlines()
    head = lines[0].split(",")
    k = head.index("confining_stress_mpa")
    rng = np.random.default_rng(5)
    out = [lines[0] + ",lateral_load_kn"]
    for ln in lines[1:]:
        s3 = float(ln.split(",")[k])
        out.append(ln + f",{s3 * 1.8 + rng.normal(0, 0.3):.3f}")      # a load cell that reads the confinement
    data.write_text("\n".join(out) + "\n")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
    rep = diagnose(STUDY, data, "dem", "smoke", tmp_path / "out", client=client, progress=False, repeats=1,
                   log=lambda *a: None, write=False)
    by = {e["covariate"]: e for e in rep["screen"]}
    assert "lateral_load_kn" in by["confining_stress_mpa"]["confounded_with"]
    assert "confining_stress_mpa" in by["lateral_load_kn"]["confounded_with"]
    assert rep["cause"] is None and "confounded" in rep["verdict"]


def test_a_significant_effect_of_the_wrong_sign_names_no_mechanism(fake, tmp_path, monkeypatch, client):
    # the stand-in's original joint form (fake_solver.JOINTS "legacy") makes denser joints stronger than sparse
    # ones: a significant effect, but not the physics of joints
    monkeypatch.setitem(fake.JOINTS, "form", "legacy")
    monkeypatch.setitem(LEVELS, "joints", ("joint_spacing_mm", [20.0, 30.0, 50.0, 80.0, 150.0, 300.0]))
    rep = run_diagnosis(tmp_path, monkeypatch, client, "joints", write=False)
    assert rep["cause"]["covariate"] == "joint_spacing_mm" and rep["cause"]["direction"] == "raises"
    assert rep["cause"]["mechanism"] is None and "wrong sign" in rep["cause"]["why"]
    assert rep["extension"] is None and rep["runs"]["extension"] == 0


def test_a_failed_run_is_one_line_and_the_next_diagnosis_resumes_from_the_cache(fake, tmp_path, monkeypatch,
                                                                                 client):
    from compare.errors import RockcutError
    data = make_dataset(tmp_path / "measured.csv", "rate", TRUE_THETA["rate"], client=client)
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
    original = fake.run_indentation

    def flaky(material, pick, setup, *, mechanisms=(), **kw):
        if any(getattr(m, "sensitivity", None) == 0.3 for m in mechanisms):
            raise RuntimeError("solver blew up")
        return original(material, pick, setup, mechanisms=mechanisms, **kw)
    monkeypatch.setattr(fake, "run_indentation", flaky)
    kw = dict(client=client, progress=False, repeats=1, log=lambda *a: None, write=False)
    with pytest.raises(RockcutError, match=r"diagnose: the extension run .* failed: RuntimeError: solver blew up"):
        diagnose(STUDY, data, "dem", "smoke", tmp_path / "out", **kw)
    monkeypatch.setattr(fake, "run_indentation", original)
    # the next command (its own cluster: a client that retried the same key would get the old error back from
    # its scheduler, see the report) runs only what did not finish
    from distributed import Client
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as fresh:
        rep = diagnose(STUDY, data, "dem", "smoke", tmp_path / "out", **{**kw, "client": fresh})
    # the baseline and the grid's other thetas finished the first time: only the failed runs are run again
    assert rep["runs"]["baseline"] == 0 and rep["runs"]["extension_grid"] == 8
    assert rep["cause"]["mechanism"] == "rate"
