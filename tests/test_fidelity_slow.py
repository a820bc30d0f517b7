"""Baseline fidelity at the working resolution (coarse), both solvers: paper-scale checks kept out of CI.

Run with `.venv/bin/python -m pytest -q -m slow tests/test_fidelity_slow.py`.
"""
import dataclasses

import pytest

from compare import runner


def _shallow(study, depth_mm):
    levels = {**study.setups["fidelity"]}
    coarse = {**levels["coarse"], "indentation": {**levels["coarse"].get("indentation", {}), "max_depth_mm": depth_mm}}
    return dataclasses.replace(study, setups={**study.setups, "fidelity": {**levels, "coarse": coarse}})


@pytest.mark.slow
@pytest.mark.parametrize("method", ["fem", "dem"])
def test_elastic_cone_at_coarse_is_sneddons(study, method, tmp_path):
    """`rockcut run ... --test indentation --fidelity coarse --elastic` up to 3 mm: exponent 2 +- 0.3 (Sneddon's
    h^2; the cone's tip sphere and the first elements or grains in contact make the start step-wise) and a force
    within 25 % of Sneddon's (Sneddon is approximate for a 40 deg cone: 10-25 % in the literature)."""
    summary = runner.run_test(_shallow(study, 3.2), "b", method, "indentation", "coarse", tmp_path / method,
                              elastic=True, log=print)
    check = summary["elastic_check"]
    assert check is not None, "the run did not reach 3 mm"
    assert abs(check["exponent"] - 2.0) <= 0.3, check
    assert abs(check["ratio"] - 1.0) <= 0.25, check
