"""The walkthrough case script runs at smoke fidelity, and its numbers hold together (as scikit-fem tests its
examples): the lab's numbers are Table 3-4's, Eq. 5 recomputed by the script agrees with the run's SE, Eq. 6
follows, and the class is Table 6's rule applied to the numbers it printed."""
import importlib.util
import math

import pytest

from conftest import STUDY


def _walkthrough():
    spec = importlib.util.spec_from_file_location("walkthrough", STUDY / "walkthrough.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_walkthrough_at_smoke_fidelity(tmp_path, capsys):
    from compare.classify import CLASSES, classify
    found = _walkthrough().main(["--fidelity", "smoke", "--methods", "fem", "--out", str(tmp_path), "--workers", "1"])
    text = capsys.readouterr().out
    b = found["b"]
    assert b["lab_fmax_kn"] == pytest.approx((1.95 + 1.36 + 1.00 + 2.18 + 0.85) / 5)     # Table 4, layer b
    fem = b["methods"]["fem"]
    assert abs(fem["calibration"]["ucs_mpa"] / 21.35 - 1) < 0.25                        # calibrated near Table 3
    assert 0.01 < fem["fmax_kn"] < 20 and 0 < fem["volume_cm3"] < 5
    assert fem["se_kwh_m3"] == pytest.approx(fem["se_run_kwh_m3"], rel=1e-6)             # Eq. 5 twice, same number
    assert fem["icr_m3_h"] == pytest.approx(0.8 * 200.0 / fem["se_kwh_m3"])              # Eq. 6
    cls = classify(fem["calibration"]["ucs_mpa"], fem["fmax_kn"], fem["se_kwh_m3"])
    assert fem["class"] == cls["class"] and fem["class"] in CLASSES
    assert f"indentation F-max {fem['fmax_kn']:.2f} kN" in text and math.isfinite(fem["fmean_kn"])
    assert (tmp_path / "b_indentation.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "b_cut_forces.png").is_file()
