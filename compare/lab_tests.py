"""Raw lab tests (`lab_tests.csv`): peak loads and specimen sizes, reduced by Eq. 1-4 into a layer's values.

One row per tested specimen: `layer`, `specimen`, `test` (ucs, bts or triaxial), `diameter_mm`, `height_mm`
(a Brazilian disc's thickness), `peak_load_kn`, and for triaxial rows `confining_stress_mpa` (sigma3); a
triaxial row's sigma1 is its peak load over the section. The reduction: UCS = mean of Eq. 1, BTS = mean of
Eq. 2, (c, phi) from the least-squares line sigma1 = sigma0 + k sigma3 through the triaxial rows (Eq. 3, 4).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

from . import lab, units
from .errors import CaseError
from .schema import Choice, Number, Text, check_table

LAB_TEST_FIELDS = {
    "specimen": Text(meaning="specimen id, unique in the file"),
    "test": Choice(("ucs", "bts", "triaxial"), meaning="the test"),
    "diameter_mm": Number(0.0, 1000.0, low_open=True, unit="mm", meaning="specimen diameter"),
    "height_mm": Number(0.0, 1000.0, low_open=True, unit="mm", meaning="height (a disc's thickness)"),
    "peak_load_kn": Number(0.0, 1e5, low_open=True, unit="kN", meaning="peak load"),
    "confining_stress_mpa": Number(0.0, 500.0, required=False, unit="MPa", meaning="sigma3 of a triaxial test"),
}


def load_lab_tests(path, layers):
    """Checked rows of lab_tests.csv (None where the study has no such file)."""
    from .case import _csv_value, _delimiter, read_text
    path = Path(path)
    if not path.is_file():
        return None
    numbered = [(i, ln) for i, ln in enumerate(read_text(path).splitlines(), start=1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if len(numbered) < 2:
        raise CaseError(path, "<header>", None, "expected a header row and one row per specimen")
    reader = csv.DictReader([ln for _, ln in numbered], delimiter=_delimiter(numbered[0][1]))
    rows, seen = [], {}
    for (line_no, _), row in zip(numbered[1:], reader):
        where = f"line {line_no}."
        layer = (row.pop("layer", "") or "").strip()
        if layer not in layers:
            raise CaseError(path, where + "layer", layer, f"expected one of {', '.join(layers)}")
        values = {k: _csv_value(v or "") for k, v in row.items() if k is not None}
        checked = check_table(path, where, {k: v for k, v in values.items() if v is not None}, LAB_TEST_FIELDS)
        if checked["test"] == "triaxial" and checked.get("confining_stress_mpa") is None:
            raise CaseError(path, where + "confining_stress_mpa", None, "missing: a triaxial row needs sigma3")
        if (layer, checked["specimen"]) in seen:
            raise CaseError(path, where + "specimen", checked["specimen"],
                            f"duplicate: line {seen[(layer, checked['specimen'])]} has the same specimen id")
        seen[(layer, checked["specimen"])] = line_no
        rows.append({"layer": layer, **checked})
    return rows


def reduce_layer(rows, layer):
    """Eq. 1-4 on one layer's rows: {ucs_mpa, bts_mpa, cohesion_mpa, friction_angle_deg, n_*} (None if no data)."""
    mine = [r for r in rows if r["layer"] == layer]
    area = lambda r: math.pi * (r["diameter_mm"] * units.MM) ** 2 / 4.0      # noqa: E731
    ucs = [lab.ucs(r["peak_load_kn"] * units.KN, area(r)) for r in mine if r["test"] == "ucs"]
    bts = [lab.brazilian_tensile_strength(r["peak_load_kn"] * units.KN, r["diameter_mm"] * units.MM,
                                          r["height_mm"] * units.MM) for r in mine if r["test"] == "bts"]
    tri = [(r["confining_stress_mpa"] * units.MPA, r["peak_load_kn"] * units.KN / area(r))
           for r in mine if r["test"] == "triaxial"]
    out = {"ucs_mpa": sum(ucs) / len(ucs) / units.MPA if ucs else None, "n_ucs": len(ucs),
           "bts_mpa": sum(bts) / len(bts) / units.MPA if bts else None, "n_bts": len(bts),
           "cohesion_mpa": None, "friction_angle_deg": None, "n_triaxial": len(tri), "triaxial_r2": None}
    if len(tri) >= 2 and len({s3 for s3, _ in tri}) >= 2:
        fit = lab.triaxial_fit([s3 for s3, _ in tri], [s1 for _, s1 in tri])
        out.update(cohesion_mpa=fit.cohesion / units.MPA, friction_angle_deg=fit.friction_angle_deg,
                   triaxial_r2=fit.r_squared)
    return out


def reduction_report(study):
    """Per layer: the reduced value beside the value layers.toml gives, and their relative difference."""
    rows = load_lab_tests(study.folder / "lab_tests.csv", study.layers)
    if rows is None:
        return None
    report = {}
    for name, layer in study.layers.items():
        red = reduce_layer(rows, name)
        report[name] = {k: {"reduced": red[k], "layers_toml": layer.properties.get(k),
                            "rel": (red[k] / layer.properties[k] - 1.0) if red[k] is not None else None}
                        for k in ("ucs_mpa", "bts_mpa", "cohesion_mpa", "friction_angle_deg")}
        report[name]["counts"] = {k: red[k] for k in ("n_ucs", "n_bts", "n_triaxial")}
    return report
