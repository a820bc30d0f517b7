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


@pytest.mark.slow
def test_femcut_elastic_cone_at_coarse_with_a_tip_zone_is_sneddons(study, tmp_path):
    """The same check with femcut's tip zone (fem_tip_resolution_mm = 0.25: the elements within 3 mm of the tip
    bisected to 0.25 mm, the 1 mm mesh elsewhere): the tip sphere (0.5 mm) and the first contact ring are then
    resolved. The default coarse mesh fails this check (0.711 of Sneddon, exponent 2.557)."""
    shallow = _shallow(study, 3.2)
    levels = {**shallow.setups["fidelity"]}
    levels["coarse"] = {**levels["coarse"], "indentation": {**levels["coarse"]["indentation"],
                                                            "fem_tip_resolution_mm": 0.25}}
    zoned = dataclasses.replace(shallow, setups={**shallow.setups, "fidelity": levels})
    summary = runner.run_test(zoned, "b", "fem", "indentation", "coarse", tmp_path / "fem", elastic=True, log=print)
    check = summary["elastic_check"]
    assert check is not None, "the run did not reach 3 mm"
    assert abs(check["exponent"] - 2.0) <= 0.3, check
    assert abs(check["ratio"] - 1.0) <= 0.25, check


# Issue 10's done-means, at coarse; each tolerance says why it is what it is. The Table 4 check passes for femcut
# (four of five layers, with the toughness fitted on all five; femcut/README.md) and fails for demcut, and the cut
# check fails (femcut forms no chip in the cut).
# Five seeds, as the lab tested five specimens per layer: demcut's packing changes with the seed, and femcut's
# strength draw does where the study sets a strength spread (the reference case does: fem_strength_cov). One
# run's F-max is one draw of where its first chip breaks out (femcut/README.md, "velocity study").
SEEDS = (0, 1, 2, 3, 4)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["dem", "fem"])
def test_indentation_fmax_inside_table4_ci_on_four_of_five_layers(study, method, tmp_path):
    """The mean simulated F-max inside the lab's 95 % CI of the mean on at least four of the five layers (the
    issue's criterion: one layer may miss, since the five are fitted with one model)."""
    from compare.fidelity import format_table4, indentation_against_table4
    check = indentation_against_table4(study, method, "coarse", tmp_path, seeds=SEEDS)
    print(format_table4(check, method))
    assert sum(c["inside"] for c in check.values()) >= 4, format_table4(check, method)


@pytest.mark.slow
def test_linear_cuts_of_b_agree(study, tmp_path):
    """The two solvers' F-bar-max within 30 % of each other and their cut volumes within a factor of 2 (the
    issue's criteria: they model one rock under one pick, and their volumes count the same detached rock)."""
    from compare.fidelity import linear_cuts_against_each_other
    check = linear_cuts_against_each_other(study, "b", "coarse", tmp_path)
    print(check)
    assert abs(check["fem_over_dem"]["fmax_kn"] - 1.0) <= 0.30, check
    assert 0.5 <= check["fem_over_dem"]["volume_cm3"] <= 2.0, check
