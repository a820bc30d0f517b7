"""Cuttability classes of the reference study (section 4.2, Table 6).

Bands, each criterion on its own: easy  sigma_c <= 40 MPa, F-bar-max <= 2.0 kN, SE <= 5.0 kWh/m3;
middle  40 < sigma_c <= 80, 2.0 < F-bar-max <= 4.0, 5.0 < SE <= 10.0; difficult above.

Table 6 is reproduced by the worst of the sigma_c and F-bar-max levels (the default rule): by its SE
band, layer b (SE = 10.00) would be "middle", yet the paper calls it "easy". The strict rule takes the
worst of every criterion that is available. Both are reported, with a flag where they disagree.
"""
from __future__ import annotations

import math

CLASSES = ("easy", "middle", "difficult")
BANDS = {                       # upper bounds of easy and middle, inclusive
    "ucs_mpa": (40.0, 80.0),
    "fmax_kn": (2.0, 4.0),
    "se_kwh_m3": (5.0, 10.0),
}


def level(criterion, value):
    """The class that one criterion alone gives, or None where the value is missing."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    easy, middle = BANDS[criterion]
    if value <= easy:
        return "easy"
    if value <= middle:
        return "middle"
    return "difficult"


def _worst(levels):
    present = [lv for lv in levels if lv is not None]
    if not present:
        return None
    return max(present, key=CLASSES.index)


def classify(ucs_mpa, fmax_kn, se_kwh_m3=None):
    """Return a dict: class (Table 6 rule), class_strict (all criteria), levels, disagree flag, reason."""
    levels = {k: level(k, v) for k, v in (("ucs_mpa", ucs_mpa), ("fmax_kn", fmax_kn), ("se_kwh_m3", se_kwh_m3))}
    default = _worst([levels["ucs_mpa"], levels["fmax_kn"]])
    strict = _worst(levels.values())
    out = {"class": default, "class_strict": strict, "levels": levels, "disagree": default != strict}
    if out["disagree"]:
        # only SE can make the strict rule worse than the default one
        out["reason"] = (f"SE = {se_kwh_m3:.2f} kWh/m3 falls in the '{levels['se_kwh_m3']}' band, worse than the "
                         f"'{default}' that strength and F-bar-max give (the paper's Table 6 ignores SE here)")
    return out
