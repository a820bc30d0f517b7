"""cases/chuanyandong/chipping.py, the example, run as a user runs it."""
import subprocess
import sys

import pytest

from compare.chipping import leave_one_out

from conftest import ROOT


def test_the_chipping_example_prints_the_windows_and_the_baselines():
    out = subprocess.run([sys.executable, str(ROOT / "cases" / "chuanyandong" / "chipping.py")], capture_output=True,
                         text=True, check=True).stdout
    assert "  a    N = 2.04  (95 % CI 1.23-2.86)" in out
    assert "  N 4.36-4.66: bU, b, bD, aD" in out and "  N 2.23-2.86: b, bD, a, aD" in out
    assert "  a          1.86     4.21   +127%     1.94     +5%" in out


def test_a_bad_study_is_one_line(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "cases" / "chuanyandong" / "chipping.py"), str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode == 1 and run.stderr.count("\n") == 1 and run.stderr.startswith("chipping.py: error:")


def test_leave_one_out_fits_on_the_others_only(study):
    p = leave_one_out(study, 9.0)
    # a's prediction by the others' F-max: (2.224 + 1.468 + 1.848 + 2.23) / 4
    assert p["a"]["constant_f_kn"] == pytest.approx((2.224 + 1.468 + 1.848 + 2.23) / 4, abs=1e-3)
    n_others = [p[k]["measured_kn"] * 1e3 / (study.layer(k).bts_mpa * 81.0) for k in ("bU", "b", "bD", "aD")]
    assert p["a"]["constant_n_kn"] == pytest.approx(sum(n_others) / 4 * 11.21 * 81.0 / 1e3)


def test_table_4_rejects_tensile_scaling_and_a_tensile_study_does_not(study):
    from types import SimpleNamespace

    from compare.chipping import tensile_scaling
    t = tensile_scaling(study)
    assert t["n"] == 5 and t["exponent"] == pytest.approx(0.128, abs=0.001) and t["p_exponent_1"] < 0.05
    assert t["ci95"][0] < 0 < t["ci95"][1] < 1
    assert tensile_scaling(study, "specimens")["n"] == 25
    # specimens whose F-max is 0.4 BTS, each layer off by up to 10 % and each specimen too: b = 1 is not rejected
    bts = {"p": 3.0, "q": 6.0, "r": 12.0}
    layer_factor = {"p": 1.1, "q": 0.9, "r": 1.05}
    scatter = (0.9, 1.0, 1.1, 1.05, 0.95)
    specimens = [SimpleNamespace(layer=k, fmax_kn=0.4 * b * layer_factor[k] * s) for k, b in bts.items() for s in scatter]
    tensile = SimpleNamespace(layers={k: SimpleNamespace(bts_mpa=b) for k, b in bts.items()},
                              specimens_of=lambda name: [s for s in specimens if s.layer == name])
    for on in ("layers", "specimens"):
        t = tensile_scaling(tensile, on)
        assert t["exponent"] == pytest.approx(1.0, abs=0.1) and t["p_exponent_1"] > 0.2
    one = SimpleNamespace(layers={"p": SimpleNamespace(bts_mpa=3.0)}, specimens_of=lambda name: specimens[:5])
    assert tensile_scaling(one) is None and tensile_scaling(one, "specimens") is None
