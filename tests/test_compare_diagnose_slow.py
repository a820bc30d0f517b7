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
