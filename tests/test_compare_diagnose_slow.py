"""The screen's false-positive rate: over 50 datasets with no hidden effect (the stand-in's forces, a bias per
layer, 12 % lognormal noise, the same distractor columns as tests/test_compare_diagnose.py), the diagnosis names
a cause in at most 10 % of them (the screen's family-wise level is alpha = 5 %)."""
import json

import pytest

from compare.diagnose import diagnose

from conftest import STUDY
from test_compare_diagnose import client, fake, make_dataset  # noqa: F401  (fixtures)

N_NULL = 50


@pytest.mark.slow
def test_false_positive_rate_over_50_null_datasets(fake, tmp_path, monkeypatch, client):  # noqa: F811
    named, mechanisms = [], []
    for k in range(N_NULL):
        folder = tmp_path / f"null-{k}"
        folder.mkdir()
        monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "truth-cache"))
        data = make_dataset(folder / "measured.csv", None, None, seed=1000 + k, client=client)
        monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "diag-cache"))
        rep = diagnose(STUDY, data, "dem", "smoke", folder / "out", client=client, progress=False, repeats=1,
                       seed=k, log=lambda *a: None, write=False)
        if rep["cause"] is not None:
            named.append(rep["cause"]["covariate"])
            mechanisms.append(rep["cause"]["mechanism"])
    rate = len(named) / N_NULL
    (tmp_path / "fpr.json").write_text(json.dumps({"rate": rate, "named": named, "mechanisms": mechanisms}))
    print(f"false-positive rate over {N_NULL} null datasets: {rate:.0%} ({named})")
    assert rate <= 0.10, named


N_POWER = 20


@pytest.mark.slow
@pytest.mark.parametrize("mechanism", ["confinement", "moisture", "joints", "wear", "rate"])
def test_power_and_coverage_over_20_datasets(fake, tmp_path, monkeypatch, client, mechanism):  # noqa: F811
    """How often a hidden mechanism is named (power), its theta's interval covers the truth (or the scale's
    interval covers 1, for confinement), and the gain's p is below 0.05, over 20 datasets of 2 layers x 12 rows
    with 12 % noise. The numbers are printed (docs/diagnosis.md quotes them); the assertions are loose sanity
    bounds, not the goals."""
    from test_compare_diagnose import LEVELS, TRUE_THETA
    named = covered = gained = 0
    thetas = []
    for k in range(N_POWER):
        folder = tmp_path / f"d{k}"
        folder.mkdir()
        monkeypatch.setenv("ROCKCUT_CACHE", str(folder / "truth-cache"))
        data = make_dataset(folder / "measured.csv", mechanism, TRUE_THETA[mechanism], seed=500 + k, client=client)
        monkeypatch.setenv("ROCKCUT_CACHE", str(folder / "diag-cache"))
        rep = diagnose(STUDY, data, "dem", "smoke", folder / "out", client=client, progress=False, repeats=1,
                       seed=k, log=lambda *a: None, write=False)
        c = rep["cause"]
        if c is None or c["covariate"] != LEVELS[mechanism][0] or c["mechanism"] != mechanism:
            continue
        named += 1
        if TRUE_THETA[mechanism] is None:
            lo, hi = rep["extension"]["scale"]["ci95"]
            covered += lo <= 1.0 <= hi
        else:
            thetas.append(round(c["theta"], 3))
            covered += c["theta_ci95"][0] <= TRUE_THETA[mechanism] <= c["theta_ci95"][1]
        gained += rep["gain_p"] is not None and rep["gain_p"] < 0.05
    print(f"{mechanism}: named {named}/{N_POWER}, interval covers the truth {covered}/{named}, "
          f"gain p < 0.05 {gained}/{N_POWER}; theta {thetas} (truth {TRUE_THETA[mechanism]})")
    assert named >= N_POWER // 2 and covered >= 0.8 * named
