"""rockcut diagnose on data made by femcut itself (not the stand-in), one hidden mechanism at a time, at smoke
fidelity: 24 rows of layer b, 12 % lognormal noise, the two never-seen distractor columns and a known condition
that varies with no effect (tests/test_compare_diagnose.py `make_dataset`). The truth and the diagnosis use
separate run caches (the diagnosis re-runs everything it predicts) and share the calibration.

Moisture is tests/test_compare_diagnose_cli.py (the whole command). Confinement, wear, rate and the null
run in CI too: 7-15 femcut smoke runs each, about 3 min for the four on 2 idle cores. Joints is `slow`: a
jointed femcut run costs twice a plain one and its truth is made at six seeds, 290 s of a 19 min CI; the
stand-in's joint diagnosis (tests/test_compare_diagnose.py) stays in CI.

    NUMBA_NUM_THREADS=1 .venv/bin/python -m pytest -s tests/test_compare_diagnose_femcut.py
    NUMBA_NUM_THREADS=1 .venv/bin/python -m pytest -s -m slow tests/test_compare_diagnose_femcut.py -k joints
"""
import shutil

import pytest

from compare.diagnose import diagnose

import test_compare_diagnose
from conftest import STUDY
from test_compare_diagnose import make_dataset

# theta hidden in the data, per mechanism (None: confinement has no parameter, the fit is a force scale)
HIDDEN = {"confinement": None, "joints": 15.0, "wear": 1.0, "rate": 0.1}
COLUMN = {"confinement": "confining_stress_mpa", "joints": "joint_spacing_mm", "wear": "tip_radius_mm",
          "rate": "loading_rate_mm_s"}
# A joint changes an indentation only where a plane passes near the pick (9 mm from the free face, the chip
# a few mm deep), and where the planes fall is drawn from the run's seed. Each specimen of a jointed layer has
# its joints where they are: the joint rows are made at six seeds (100-105, one position each, none of them a
# seed the diagnosis simulates; the diagnosis averages its joint grid over its own four), at spacings a 60 mm
# specimen holds (the stand-in's 20-150 mm put a plane near the pick only by chance). With one position for
# every row (seed 0 for the truth and the diagnosis) femcut's F-max was not monotone in the spacing (0.545 kN
# intact; 0.514, 0.105, 0.309, 0.226, 0.199 at 20, 14, 9, 6, 4 mm) and no cause was named (adjusted p 0.11).
LEVELS = {"joints": ("joint_spacing_mm", [None, 4.0, 6.0, 9.0, 14.0, 20.0])}


@pytest.fixture(scope="module")
def cluster_client(tmp_path_factory, warm_kernels):
    from distributed import Client, LocalCluster
    # a worker that calibrates also keeps the calibration in its own cache: a private one, so that nothing
    # leaks into the session's cache that later tests start from
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                           env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                                "ROCKCUT_CACHE": str(tmp_path_factory.mktemp("worker-cache"))})
    with Client(cluster) as c:
        yield c
    cluster.close()


@pytest.mark.parametrize("mechanism", [pytest.param(m, marks=pytest.mark.slow) if m == "joints" else m
                                       for m in HIDDEN])
def test_femcut_data_with_a_hidden_mechanism(mechanism, tmp_path, monkeypatch, cluster_client):
    theta = HIDDEN[mechanism]
    if mechanism in LEVELS:
        monkeypatch.setitem(test_compare_diagnose.LEVELS, mechanism, LEVELS[mechanism])
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "truth-cache"))
    run_seeds = tuple(range(100, 106)) if mechanism == "joints" else (0,)
    data = make_dataset(tmp_path / "measured.csv", mechanism, theta, layers=("b",), rows_per_layer=24, seed=3,
                        client=cluster_client, method="fem", fidelity="smoke", run_seeds=run_seeds)
    shutil.copytree(tmp_path / "truth-cache" / "calibrations", tmp_path / "diag-cache" / "calibrations")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
    rep = diagnose(STUDY, data, "fem", "smoke", tmp_path / "out", client=cluster_client, progress=False, seed=3,
                   log=lambda *a: None)
    screen = {s["covariate"]: s for s in rep["screen"]}
    col = screen.get(COLUMN[mechanism], {})
    c = rep["cause"]
    print(f"\n{mechanism} (theta {theta}): verdict: {rep['verdict']}\n  {COLUMN[mechanism]}: effect "
          f"{col.get('effect')} ci95 {col.get('ci95')} p_adjusted {col.get('p_adjusted')}; cause "
          f"{None if c is None else (c['covariate'], c['mechanism'], c['theta'], c['theta_ci95'])}; gain "
          f"{rep['gain']} p {rep['gain_p']}; runs {rep['runs']}; {rep['wall_s']:.0f} s")
    assert c is not None and c["covariate"] == COLUMN[mechanism] and c["mechanism"] == mechanism, rep["verdict"]
    if theta is None:
        lo, hi = rep["extension"]["scale"]["ci95"]
        assert lo <= 1.0 <= hi
    else:
        assert c["theta_ci95"][0] <= theta <= c["theta_ci95"][1], c
    assert rep["gain"] > 0 and rep["gain_p"] < 0.05


def test_femcut_data_with_nothing_hidden_gives_no_cause(tmp_path, monkeypatch, cluster_client):
    """The same design with no mechanism on (the distractors still vary): no cause, and the smallest effect the
    data could have revealed."""
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "truth-cache"))
    data = make_dataset(tmp_path / "measured.csv", None, None, layers=("b",), rows_per_layer=24, seed=3,
                        client=cluster_client, method="fem", fidelity="smoke")
    shutil.copytree(tmp_path / "truth-cache" / "calibrations", tmp_path / "diag-cache" / "calibrations")
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
    rep = diagnose(STUDY, data, "fem", "smoke", tmp_path / "out", client=cluster_client, progress=False, seed=3,
                   log=lambda *a: None)
    print(f"\nnothing hidden: verdict: {rep['verdict']}; runs {rep['runs']}; {rep['wall_s']:.0f} s")
    assert rep["cause"] is None, rep["verdict"]
    assert rep["detectable_effect"], rep["detectable_effect"]
