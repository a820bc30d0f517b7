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
