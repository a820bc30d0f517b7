"""Eq. 5 and 6 on the paper's own numbers, and the metrics of a synthetic history."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from compare import units
from compare import metrics
from compare.metrics import mean_over, summarize_linear_cut, volume_linearity
from compare.study import paper_arithmetic


def test_se_and_icr_of_layer_b_from_the_papers_numbers():
    se = units.specific_energy_kwh_m3(0.80 * units.KN, 20 * units.MM, 0.42 * units.CM3)
    assert se == pytest.approx(10.582, abs=0.001)
    assert units.icr_m3_h(se) == pytest.approx(15.12, abs=0.01)
    # the paper's ICR of 16 m3/h is Eq. 6 applied to its rounded SE of 10
    assert units.icr_m3_h(10.0) == pytest.approx(16.0)


def test_tool_says_the_paper_rounded(study):
    notes = {a["quantity"]: a for a in paper_arithmetic(study)}
    se, icr, field = notes["se_kwh_m3"], notes["icr_m3_h"], notes["field_rate_m3_h"]
    assert se["recomputed"] == pytest.approx(10.58, abs=0.005) and se["paper"] == 10.0
    assert "10.58" in se["note"] and "rounded" in se["note"]
    assert icr["recomputed"] == pytest.approx(15.1, abs=0.05) and icr["paper"] == 16.0
    assert "15.1" in icr["note"] and "16" in icr["note"]
    assert field["recomputed"] == pytest.approx(17.5)


def test_icr_overridable_k_and_power():
    assert units.icr_m3_h(8.0, energy_transfer_ratio=0.5, cutting_power_kw=320.0) == pytest.approx(20.0)


def test_mean_over_is_displacement_weighted():
    d = np.array([0.0, 1.0, 3.0])
    f = np.array([0.0, 2.0, 2.0])
    assert mean_over(d, f, start=1.0) == pytest.approx(2.0)
    assert mean_over(d, f) == pytest.approx((1.0 + 4.0) / 3.0)


def test_linear_cut_summary_on_a_known_history():
    d = np.linspace(0.0, 0.02, 2001)
    # sawtooth of period 2 mm between 0.4 and 1.6 kN, volume growing 21 mm3 per mm
    phase = (d / 0.002) % 1.0
    fc = 400.0 + 1200.0 * phase
    hist = SimpleNamespace(displacement=d, force_cutting=fc, force_normal=0.9 * fc, force_side=np.zeros_like(d),
                           cut_volume=21e-9 * d / 1e-3)
    out = summarize_linear_cut(hist, steady_from=0.004)
    assert out["fmax_kn"] == pytest.approx(1.6, rel=0.01)
    assert out["fmean_kn"] == pytest.approx(1.0, rel=0.01)
    assert out["fnormal_mean_kn"] == pytest.approx(0.9, rel=0.01)
    assert out["volume_cm3"] == pytest.approx(0.42, rel=1e-6)
    assert out["se_kwh_m3"] == pytest.approx(1.0e3 * 0.02 / 0.42e-6 / 3.6e6, rel=0.01)
    assert out["volume_r2"] == pytest.approx(1.0, abs=1e-9)
    assert out["n_cycles"] == 10         # ten teeth; the last sample is the tenth drop


def test_volume_linearity_detects_a_curve():
    d = np.linspace(0, 1, 50)
    assert volume_linearity(d, d ** 4) < 0.9
    assert math.isnan(volume_linearity(d, np.zeros_like(d)))


def test_indentation_fmax_reads_a_chip_from_chip_volume_not_from_a_crushing_drop():
    # a crushing drop at sample 40 (no chip), then the force climbs to 2 kN; the chip separates at sample
    # 120, after which the force falls; a later higher peak belongs to the next cycle
    f = np.concatenate([np.linspace(0, 500, 40), np.full(20, 150.0), np.linspace(150, 2000, 60),
                        np.full(30, 600.0), np.linspace(600, 2600, 50)])
    chips = np.where(np.arange(f.size) >= 121, 30e-9, 0.0)
    fmax, i, chipped = metrics.indentation_fmax(f, 0.3, chips, 10e-9)
    assert chipped and fmax == pytest.approx(2000.0) and i == 119
    # debris below the chip size is not a chip: the whole maximum, and chipped is False
    fmax, i, chipped = metrics.indentation_fmax(f, 0.3, np.where(np.arange(f.size) >= 121, 5e-9, 0.0), 10e-9)
    assert not chipped and fmax == pytest.approx(2600.0)
    # without a chip volume the first major force drop stands for the chip (the 500 N crushing drop is
    # below the 15 %-of-maximum drop that counts)
    fmax, i, chipped = metrics.indentation_fmax(f, 0.3)
    assert chipped and fmax == pytest.approx(2000.0)


def test_elastic_cone_check_recovers_sneddon():
    """A force that is exactly Sneddon's for the virtual apex depth gives exponent 2 and ratio 1; a stiff,
    shallow curve (1.6 x, F ~ h^1.5) is flagged outside."""
    import math
    import numpy as np
    from compare.verification import elastic_cone_check, sneddon_force
    d = np.linspace(0.0, 3.2e-3, 321)
    r_t, alpha = 0.5e-3, 40.0
    apex = r_t * (1 / math.sin(math.radians(alpha)) - 1)
    exact = sneddon_force(3.1e9, 0.22, alpha, d + apex)
    ok = elastic_cone_check(d, exact, young=3.1e9, poisson=0.22, tip_angle_deg=80.0, tip_radius=r_t)
    assert ok["exponent"] == pytest.approx(2.0, abs=1e-9) and ok["ratio"] == pytest.approx(1.0, abs=1e-9)
    assert ok["within"]
    stiff = 1.6 * exact[-1] * ((d + apex) / (d[-1] + apex)) ** 1.5
    bad = elastic_cone_check(d, stiff, young=3.1e9, poisson=0.22, tip_angle_deg=80.0, tip_radius=r_t)
    assert bad["exponent"] == pytest.approx(1.5, abs=1e-6) and not bad["within"]
    assert elastic_cone_check(d[:100], exact[:100], young=3.1e9, poisson=0.22, tip_angle_deg=80.0,
                              tip_radius=r_t) is None       # never reached 3 mm


def test_split_disc_reference_is_converged_and_its_intact_disc_is_eq2():
    """The half-disc expectation of a Brazilian disc split along its loaded diameter: the intact disc's centre
    tension is Eq. 2's to 3 % under a narrow strip, the ratio is converged in the mesh to 1 %, the arc's
    midpoint is the upper end, and a wider strip raises both ends (it spreads the load into the corners)."""
    from compare.verification import split_disc_ratios
    coarse = split_disc_ratios(6.0, 0.25, 0.1, rings=20)
    fine = split_disc_ratios(6.0, 0.25, 0.1, rings=40)
    assert abs(fine["intact_over_eq2"] - 1.0) < 0.03
    assert abs(coarse["arc_midpoint"] / fine["arc_midpoint"] - 1.0) < 0.01
    assert abs(coarse["near_load"] / fine["near_load"] - 1.0) < 0.01
    assert fine["near_load"] < fine["arc_midpoint"] < 1.0
    wide = split_disc_ratios(10.0, 0.25, 0.1, rings=20)
    assert wide["arc_midpoint"] > coarse["arc_midpoint"] and wide["near_load"] > coarse["near_load"]
