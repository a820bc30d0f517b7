"""Bad study files always give a CaseError that names the file, the field, the value and what is allowed."""
import json
import math
import shutil
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from compare.case import LAYER_FIELDS, load_study
from compare.errors import CaseError

from conftest import STUDY

REQUIRED_NUMERIC = [k for k, r in LAYER_FIELDS.items() if r.required and hasattr(r, "low")]
LAYERS = ["bU", "b", "bD", "a", "aD"]


def _toml_value(v):
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)          # a JSON string is a valid TOML basic string
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    return str(v)


def _rewrite_layer_field(text, layer, field, value):
    """Replace (value given) or delete (value None) `field` in [layers.LAYER] of layers.toml text."""
    out, inside = [], False
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            inside = stripped == f"[layers.{layer}]"
        if inside and stripped.split("=")[0].strip() == field:
            if value is not None:
                out.append(f"{field} = {_toml_value(value)}")
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def _copy_study(tmp_path):
    dst = tmp_path / "study"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(STUDY, dst)
    return dst


bad_values = st.one_of(
    st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")),
    st.floats(-1e6, -1e-6),                       # negative strengths and moduli
    st.just(0.0) ,
    st.text(st.characters(blacklist_categories=("Cc", "Cs")), max_size=5),   # wrong type
    st.booleans(),
    st.just(None),                                # missing
)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(layer=st.sampled_from(LAYERS), field=st.sampled_from(REQUIRED_NUMERIC), value=bad_values)
def test_bad_layer_field_gives_named_error(tmp_path, layer, field, value):
    folder = _copy_study(tmp_path)
    path = folder / "layers.toml"
    path.write_text(_rewrite_layer_field(path.read_text(), layer, field, value))
    if field == "poisson" and value == 0.0:
        value = -1.0                               # 0 is a legal Poisson ratio; make it illegal
        path.write_text(_rewrite_layer_field(path.read_text(), layer, field, value))
    with pytest.raises(CaseError) as info:
        load_study(folder)
    err = info.value
    assert err.file.endswith("layers.toml")
    assert err.field == f"layers.{layer}.{field}"
    msg = str(err)
    assert f"layers.{layer}.{field}" in msg and ("missing" in msg or "expected" in msg)
    assert "[" in msg or "(" in msg or "missing" in msg          # the allowed range is spelled out


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(row=st.integers(0, 24), value=st.one_of(st.just("nan"), st.just("-1.5"), st.just("abc"), st.just("0")))
def test_bad_measured_force_gives_named_error(tmp_path, row, value):
    folder = _copy_study(tmp_path)
    path = folder / "indentation.csv"
    lines = path.read_text().splitlines()
    header_at = next(i for i, ln in enumerate(lines) if ln.startswith("layer,"))
    cols = lines[header_at].split(",")
    target = header_at + 1 + row
    cells = lines[target].split(",")
    cells[cols.index("fmax_kn")] = value
    lines[target] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(CaseError) as info:
        load_study(folder)
    assert info.value.file.endswith("indentation.csv")
    # the line as an editor counts it (comments and the header come first)
    assert info.value.field == f"line {target + 1}.fmax_kn"
    assert "(0, 100] kN" in str(info.value)


def test_specimen_properties_must_match_the_layer(tmp_path):
    folder = _copy_study(tmp_path)
    path = folder / "indentation.csv"
    path.write_text(path.read_text().replace("b,b-1,indentation,2.75,21.35", "b,b-1,indentation,2.75,99.0"))
    with pytest.raises(CaseError, match=r"line 9\.ucs_mpa.*must equal layers.toml's b.ucs_mpa = 21.35"):
        load_study(folder)


def test_bad_setup_is_named(tmp_path):
    folder = _copy_study(tmp_path)
    path = folder / "setups.toml"
    path.write_text(path.read_text().replace("depth_of_cut_mm = 2.0", "depth_of_cut_mm = -2.0"))
    with pytest.raises(CaseError, match=r"setups.toml: field 'linear_cut.depth_of_cut_mm' = -2.0: out of range"):
        load_study(folder)


def test_a_slit_fraction_without_flat_joints_is_refused(tmp_path):
    folder = _copy_study(tmp_path)
    path = folder / "setups.toml"
    text = path.read_text()
    assert 'dem_bonds = "brittle"' in text
    path.write_text(text.replace('dem_bonds = "brittle"', 'dem_bonds = "brittle"\ndem_slit_fraction = 0.2', 1))
    with pytest.raises(CaseError, match=r"'model.dem_slit_fraction' = 0.2: only flat-joint bonds have slits"):
        load_study(folder)
    path.write_text(path.read_text().replace('dem_bonds = "brittle"', 'dem_bonds = "flat_joint"', 1))
    model = load_study(folder).setups["model"]
    assert (model["dem_bonds"], model["dem_slit_fraction"]) == ("flat_joint", 0.2)


def test_missing_file_is_named(tmp_path):
    folder = _copy_study(tmp_path)
    (folder / "setups.toml").unlink()
    with pytest.raises(CaseError, match="setups.toml"):
        load_study(folder)


def test_reference_study_is_valid_and_complete(study):
    assert list(study.layers) == LAYERS
    assert len(study.specimens) == 25
    b = study.layer("b")
    assert b.micro_properties["bond_tensile_strength_mpa"] == 7.0
    assert b.paper_simulation["volume_cm3"] == 0.42
    assert b.field_rate["cutting_rate_m3_h"] == 17.5
    raw = tomllib.loads((STUDY / "layers.toml").read_text())
    assert raw["layers"]["bD"]["joint_sets"][0]["count"] == 250


@pytest.mark.parametrize("file,old,new,field", [
    ("layers.toml", "published_se_kwh_m3 = 10.00", "published_se_kwh_m = 10.00", "layers.b.published_se_kwh_m"),
    ("layers.toml", 'published_class = "easy"', 'publishd_class = "easy"', "layers.b.publishd_class"),
    ("layers.toml", "cutting_power_kw = 200.0", "cuting_power_kw = 200.0", "layers.b.paper_simulation.cuting_power_kw"),
    ("setups.toml", "cutting_power_kw = 200.0", "cuting_power_kw = 200.0", "roadheader.cuting_power_kw"),
    ("setups.toml", "min_chip_volume_mm3 = 10.0", "min_chip_volum_mm3 = 10.0", "indentation.min_chip_volum_mm3"),
])
def test_misspelt_key_is_refused_with_a_hint(tmp_path, file, old, new, field):
    """A misspelt optional key used to be kept as description: renaming published_se_kwh_m3 silently flipped
    layer b's strict class. Now it is an error naming the key and the closest declared one."""
    folder = _copy_study(tmp_path)
    path = folder / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(CaseError) as info:
        load_study(folder)
    assert info.value.field == field
    assert "unknown key (did you mean" in str(info.value)


def test_misspelt_csv_column_is_refused(tmp_path):
    folder = _copy_study(tmp_path)
    path = folder / "indentation.csv"
    path.write_text(path.read_text().replace(",loading_rate_mm_s,", ",loading_rate_mm_per_s,"))
    with pytest.raises(CaseError, match=r"line 3\.loading_rate_mm_per_s.*unknown column \(did you mean 'loading_rate_mm_s'"):
        load_study(folder)


def test_duplicate_specimen_id_is_refused(tmp_path):
    folder = _copy_study(tmp_path)
    path = folder / "indentation.csv"
    path.write_text(path.read_text().replace("b,b-2,", "b,b-1,"))
    with pytest.raises(CaseError, match=r"line 10\.specimen.*duplicate: line 9 has the same specimen id"):
        load_study(folder)


def test_layer_property_columns_may_be_left_out(tmp_path):
    """A measured CSV without the layer-property columns takes them from layers.toml."""
    import csv as _csv
    folder = _copy_study(tmp_path)
    path = folder / "indentation.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    rows = list(_csv.DictReader(lines))
    keep = [c for c in rows[0] if c not in ("density_g_cm3", "ucs_mpa", "e_gpa", "poisson", "softening_coefficient",
                                             "bts_mpa", "cohesion_mpa", "friction_angle_deg")]
    with open(path, "w", newline="") as fh:
        w = _csv.DictWriter(fh, keep, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    study = load_study(folder)
    b1 = next(s for s in study.specimens if s.specimen == "b-1")
    assert b1.conditions["ucs_mpa"] == 21.35 and b1.conditions["softening_coefficient"] == 0.77
