"""Table 6 of the reference study, reproduced from Tables 3 and 4."""
import pytest

from compare.classify import classify, level
from compare.study import study_report

TABLE6 = {"bU": "middle", "b": "easy", "bD": "easy", "a": "middle", "aD": "difficult"}


def test_table6_reproduced_for_all_five_layers(study):
    """The class computed from the measured UCS and the specimens' mean F-max (never read from the file's
    published_class) reproduces Table 6, and agrees with what the study file says the paper published."""
    rows = {r["layer"]: r for r in study_report(study)}
    assert set(rows) == set(TABLE6)
    for name, expected in TABLE6.items():
        assert rows[name]["class"] == expected, name
        assert rows[name]["class"] == study.layer(name).published_class, name


def test_table6_class_follows_the_data_not_the_published_value(study):
    """Move aD's specimens below 2 kN and its UCS into the middle band: the class must follow the data."""
    import dataclasses
    from compare.case import Layer
    from compare.study import layer_report
    low = tuple(dataclasses.replace(s, fmax_kn=1.0) if s.layer == "aD" else s for s in study.specimens)
    lay = study.layer("aD")
    props = {**lay.properties, "ucs_mpa": 60.0}
    layers = {**study.layers, "aD": Layer("aD", props, lay.joint_sets, lay.micro_properties,
                                          lay.paper_simulation, lay.field_rate)}
    changed = dataclasses.replace(study, specimens=low, layers=layers)
    row = layer_report(changed, "aD")
    assert row["published_class"] == "difficult" and row["class"] == "middle"


def test_table6_fmax_is_the_mean_of_table4(study):
    published = {"bU": 2.22, "b": 1.47, "bD": 1.85, "a": 1.86, "aD": 2.23}
    for r in study_report(study):
        # Table 6 rounds to 0.01 kN
        assert r["fmax_kn"] == pytest.approx(published[r["layer"]], abs=0.005)


def test_layer_b_strict_rule_disagrees_because_of_se(study):
    rows = {r["layer"]: r for r in study_report(study)}
    b = rows["b"]
    assert b["class"] == "easy" and b["class_strict"] == "middle" and b["classes_disagree"]
    assert "SE = 10.00" in b["class_note"] and "middle" in b["class_note"]
    for name in ("bU", "bD", "a", "aD"):
        assert not rows[name]["classes_disagree"]


@pytest.mark.parametrize("criterion,value,expected", [
    ("ucs_mpa", 40.0, "easy"), ("ucs_mpa", 40.01, "middle"), ("ucs_mpa", 80.0, "middle"), ("ucs_mpa", 80.1, "difficult"),
    ("fmax_kn", 2.0, "easy"), ("fmax_kn", 4.0, "middle"), ("fmax_kn", 4.01, "difficult"),
    ("se_kwh_m3", 5.0, "easy"), ("se_kwh_m3", 10.0, "middle"), ("se_kwh_m3", 10.5, "difficult"),
])
def test_band_edges_are_inclusive_upper_bounds(criterion, value, expected):
    assert level(criterion, value) == expected


def test_missing_se_is_ignored_by_strict_rule():
    out = classify(30.0, 1.5, None)
    assert out["class"] == out["class_strict"] == "easy" and not out["disagree"]
