"""The candidate columns of a diagnosis: kinds, fixed features, and the reasons a column cannot be tested."""
import math

import numpy as np
import pytest

from compare.case import Specimen
from compare.diagnose_columns import build_columns
from compare.diagnose_screen import screen


def rows(**columns):
    n = len(next(iter(columns.values())))
    layers = columns.pop("layer", ["b"] * n)
    return [Specimen(layers[i], f"s{i}", "indentation", 2.0, {k: v[i] for k, v in columns.items()}) for i in range(n)]


def by_name(specimens):
    return {c.name: c for c in build_columns(specimens, 0.5)}


def test_features_are_the_fixed_ones_and_blanks_are_the_base_condition():
    cols = by_name(rows(confining_stress_mpa=[0.0, 5.0, None, 2.0], water_state=["dry", "humid", "saturated", None],
                        joint_spacing_mm=[None, 20.0, 50.0, 100.0], tip_radius_mm=[0.5, 1.0, None, 2.0],
                        loading_rate_mm_s=[0.01, 1.0, 100.0, None], ucs_mpa=[21.35] * 4))
    assert "ucs_mpa" not in cols                                   # a layer property: never a candidate
    assert list(cols["confining_stress_mpa"].x) == [0.0, 5.0, 0.0, 2.0]
    assert list(cols["water_state"].x) == [0.0, 0.5, 1.0, 0.0] and cols["water_state"].kind == "categorical"
    assert cols["joint_spacing_mm"].x == pytest.approx([0.0, 0.05, 0.02, 0.01]) and cols["joint_spacing_mm"].missing == 0
    assert list(cols["tip_radius_mm"].x) == [0.5, 1.0, 0.5, 2.0]
    assert cols["loading_rate_mm_s"].x == pytest.approx([-2.0, 0.0, 2.0, -2.0])
    assert {c.mechanism for c in cols.values()} == {"confinement", "moisture", "joints", "wear", "rate"}


def test_unknown_columns_are_numeric_or_categorical_and_blanks_take_the_layer_mean():
    cols = by_name(rows(layer=["b", "b", "b", "a", "a", "a"], hardness=[1.0, None, 3.0, 10.0, 20.0, 30.0],
                        crew=["x", "y", "x", "y", None, "x"]))
    assert cols["hardness"].kind == "numeric" and cols["hardness"].x[1] == 2.0 and cols["hardness"].mechanism is None
    assert cols["crew"].kind == "categorical" and "(blank)" in set(cols["crew"].x)


def test_reasons_a_column_cannot_be_tested():
    n = 12
    cols = by_name(rows(layer=["b"] * 6 + ["a"] * 6,
                        mostly=[1.0, 2.0, 3.0] + [None] * 9,
                        one=[7.0] * n,
                        between=[1.0] * 6 + [2.0] * 6,
                        single=[1.0] * 11 + [2.0],
                        ids=[f"id{i}" for i in range(n)],
                        fine=[float(i % 3) for i in range(n)]))
    assert cols["mostly"].reason.startswith("mostly missing (9 of 12")
    assert cols["one"].reason.startswith("constant within layers: untestable (one value")
    assert cols["between"].reason.startswith("constant within layers: untestable (it varies only between layers")
    assert cols["single"].reason.startswith("too few levels")
    assert cols["ids"].reason.startswith("too many levels")
    assert cols["fine"].reason is None


def test_the_screen_finds_a_planted_slope_and_adjusts_for_multiplicity():
    rng = np.random.default_rng(0)
    n = 24
    layer = ["b"] * 12 + ["a"] * 12
    x = rng.uniform(0, 10, n)
    specimens = rows(layer=layer, sigma=list(x), noise1=list(rng.normal(size=n)), noise2=list(rng.normal(size=n)))
    cols = build_columns(specimens, 0.5)
    lay = np.array(layer)
    r = 0.03 * x + np.where(lay == "b", 0.2, -0.1) + rng.normal(0, 0.05, n)
    scr = screen(cols, lay, r, n_perm=499, seed=1)
    by = {e["covariate"]: e for e in scr["entries"]}
    assert scr["top"] == "sigma" and scr["significant"]
    lo, hi = by["sigma"]["ci95"]
    assert lo < 0.03 < hi and by["sigma"]["p_adjusted"] < 0.01
    for name in ("noise1", "noise2"):
        assert by[name]["p_adjusted"] >= by[name]["p"]            # adjusted over all the columns screened
        assert by[name]["p_conditional_adjusted"] is not None and by[name]["given"] == "sigma"
    # the scatter after the layer bias alone (the slope still in it): the null model's residual scatter
    e = np.concatenate([r[lay == g] - r[lay == g].mean() for g in ("b", "a")])
    assert math.isclose(scr["sigma"], math.sqrt(e @ e / (n - 2)), rel_tol=1e-9)
