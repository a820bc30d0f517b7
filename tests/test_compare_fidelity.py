"""The fidelity checks (compare/fidelity.py) at smoke size, on the real solvers: the coarse tolerance tests of
tests/test_fidelity_slow.py in small. At 2 mm grains and elements the models are not expected inside Table 4's
CI, so these hold them only to the lab's order of magnitude (a factor of 4 either way; on 18 Dec demcut gave
0.54x and femcut 0.37x the lab's mean for b at smoke) and check that the comparison is made and reported."""
import json
from pathlib import Path

from compare.fidelity import format_table4, indentation_against_table4, linear_cuts_against_each_other


def test_table4_check_at_smoke(study, tmp_path):
    for method in ("dem", "fem"):
        check = indentation_against_table4(study, method, "smoke", tmp_path, layers=["b"])
        c = check["b"]
        text = format_table4(check, method)
        assert "b:" in text and ("inside" in text or "OUTSIDE" in text)
        assert 0.25 <= c["sim_kn"] / c["lab_kn"] <= 4.0, text
        assert c["inside"] == (c["lab_ci95_kn"][0] <= c["sim_kn"] <= c["lab_ci95_kn"][1])
        # whether the run chipped comes from its own summary (a run without a chip reports the curve's maximum)
        summary = json.loads(next(Path(tmp_path, method, "b").glob("s0/result.json")).read_text())
        assert c["chipped"] == [summary["chipped"]], (c, summary.get("chipped"))


def test_cut_agreement_at_smoke(study, tmp_path):
    check = linear_cuts_against_each_other(study, "b", "smoke", tmp_path)
    assert set(check["runs"]) == {"dem", "fem"}
    # the two solvers' F-bar-max within a factor of 4 of each other at smoke (fem / dem 0.98 on 18 Dec)
    assert 0.25 <= check["fem_over_dem"]["fmax_kn"] <= 4.0, check


def test_femcut_seeds_are_specimens_in_the_reference_case(study, tmp_path):
    """The reference case's strength spread (fem_strength_cov) makes each femcut seed one specimen, as the slow
    Table 4 test assumes when it averages five: at smoke two seeds of b give two F-max, and the check reports
    their mean and both runs."""
    assert study.model.get("fem_strength_cov", 0) > 0
    check = indentation_against_table4(study, "fem", "smoke", tmp_path, layers=["b"], seeds=(0, 1))["b"]
    runs = check["runs_kn"]
    assert len(runs) == 2 and runs[0] != runs[1], check
    assert abs(check["sim_kn"] - (runs[0] + runs[1]) / 2) < 1e-12, check


def test_the_check_says_which_runs_made_no_chip(study, monkeypatch, tmp_path):
    """A run without a chip reports its curve's maximum as F-max; the check passes on, run by run, which runs
    those are, so that a fit can leave them out (benchmarks/fem_toughness_lolo.py)."""
    import compare.fidelity as fidelity
    summaries = iter([{"fmax_kn": 2.0, "chipped": True}, {"fmax_kn": 4.5, "chipped": False}])
    monkeypatch.setattr(fidelity, "run_test", lambda *args, **kwargs: next(summaries))
    check = indentation_against_table4(study, "fem", "coarse", tmp_path, layers=["b"], seeds=(0, 1))["b"]
    assert check["runs_kn"] == [2.0, 4.5] and check["chipped"] == [True, False], check
