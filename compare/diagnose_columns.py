"""The candidate covariates of a diagnosis: which columns of a measured file are screened, as what, and why not.

Every column of a measured row except the bookkeeping ones (layer, specimen, test, fmax_kn) and the layer's own
properties (which equal layers.toml's and so are constant within a layer by construction) is a candidate. A
column is numeric when every reported cell is a number, else categorical.

Each mechanism reads one column through a feature fixed in advance (docs/diagnosis.md); trying several forms
and keeping the best would be a hidden multiple test:

    confinement  confining_stress_mpa   sigma3 (MPa)                         blank = 0 (unconfined)
    moisture     water_state            saturation s (compare.inputs.SATURATION)   blank = dry (0)
    joints       joint_spacing_mm       1 / spacing (1/mm)                   blank = intact (0)
    wear         tip_radius_mm          tip radius (mm)                      blank = the pick's radius (setups.toml)
    rate         loading_rate_mm_s      log10(rate / (mm/s))                 blank = the reference rate

Any other column is read as it is (numeric) or as levels (categorical, a blank is its own level); a blank numeric
cell takes its layer's mean, so that it adds nothing to a within-layer test.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .inputs import (CONDITION_DEFAULTS, MECHANISMS, REFERENCE_LOADING_RATE_MM_S, SATURATION,
                     SPECIMEN_PROPERTY_FIELDS)

BOOKKEEPING = ("layer", "specimen", "test", "fmax_kn")

# column -> (mechanism, feature label, physical sign of d log(force) / d feature)
MECHANISM_FEATURES = {
    "confining_stress_mpa": ("confinement", "sigma3 (MPa)", +1),
    "water_state": ("moisture", "saturation s", -1),
    "joint_spacing_mm": ("joints", "1/spacing (1/mm)", -1),
    "tip_radius_mm": ("wear", "tip radius (mm)", +1),
    "loading_rate_mm_s": ("rate", "log10 rate (mm/s)", +1),
}
for _col, (_mech, _label, _sign) in MECHANISM_FEATURES.items():
    assert _col in MECHANISMS[_mech].reads, (_col, _mech)     # kept in step with compare/inputs.py

SIGN_WORDS = {"confinement": "confinement raises the force", "moisture": "water lowers the force",
              "joints": "denser joints lower the force", "wear": "a blunter tip raises the force",
              "rate": "a faster loading rate raises the force"}

MOSTLY_MISSING = 0.5          # more than this fraction of blank cells: untestable
MAX_LEVELS_FRACTION = 1 / 3   # a categorical column with more levels than this fraction of the rows: untestable


@dataclass
class Column:
    name: str
    kind: str                        # "numeric" or "categorical"
    feature: str                     # what is tested: the mechanism's feature, or the column itself
    mechanism: str | None            # the mechanism that reads it through that feature
    sign: int                        # the mechanism's physical sign (0: no mechanism)
    x: np.ndarray                    # numeric: the feature per row; categorical: the level per row (str)
    raw: list                        # the cells as read
    missing: int                     # blank cells that count as not reported
    reason: str | None = None        # why it cannot be tested (None: testable)
    extra: dict = field(default_factory=dict)
    memo: dict = field(default_factory=dict, repr=False, compare=False)   # per row set: (reason, design)

    @property
    def testable(self):
        return self.reason is None


def _is_blank(v):
    return v is None or (isinstance(v, float) and math.isnan(v))


def candidate_names(specimens):
    names = []
    for s in specimens:
        for k in s.conditions:
            if k not in BOOKKEEPING and k not in SPECIMEN_PROPERTY_FIELDS and k not in names:
                names.append(k)
    return names


def mechanism_feature(column, value, pick_tip_radius_mm):
    """The fixed feature of a mechanism column for one cell (a blank is the base model's condition)."""
    if column == "confining_stress_mpa":
        return float(CONDITION_DEFAULTS["confining_stress_mpa"] if _is_blank(value) else value)
    if column == "water_state":
        return SATURATION[CONDITION_DEFAULTS["water_state"] if _is_blank(value) else value]
    if column == "joint_spacing_mm":
        return 0.0 if _is_blank(value) else 1.0 / float(value)
    if column == "tip_radius_mm":
        return float(pick_tip_radius_mm if _is_blank(value) else value)
    if column == "loading_rate_mm_s":
        return math.log10(REFERENCE_LOADING_RATE_MM_S if _is_blank(value) else float(value))
    raise KeyError(column)


def build_columns(specimens, pick_tip_radius_mm):
    """Every candidate column of the rows, with its feature and, where it cannot be tested, the reason."""
    layers = np.array([s.layer for s in specimens])
    out = []
    for name in candidate_names(specimens):
        raw = [s.conditions.get(name) for s in specimens]
        reported = [v for v in raw if not _is_blank(v)]
        if name in MECHANISM_FEATURES:
            mech, label, sign = MECHANISM_FEATURES[name]
            x = np.array([mechanism_feature(name, v, pick_tip_radius_mm) for v in raw], dtype=float)
            kind = "categorical" if name == "water_state" else "numeric"
            # a blank spacing means intact rock, a defined condition; other blanks are not reported
            missing = 0 if name == "joint_spacing_mm" else len(raw) - len(reported)
            col = Column(name, kind, label, mech, sign, x, raw, missing)
            if name == "water_state":
                col.extra["levels"] = sorted({CONDITION_DEFAULTS["water_state"] if _is_blank(v) else v for v in raw},
                                             key=lambda w: SATURATION[w])
        elif reported and all(isinstance(v, float) for v in reported):
            x = np.array([math.nan if _is_blank(v) else float(v) for v in raw], dtype=float)
            for lay in np.unique(layers):                 # a blank takes its layer's mean: no within-layer weight
                m = layers == lay
                vals = x[m][~np.isnan(x[m])]
                x[m & np.isnan(x)] = vals.mean() if vals.size else 0.0
            col = Column(name, "numeric", name, None, 0, x, raw, len(raw) - len(reported))
        else:
            x = np.array(["(blank)" if _is_blank(v) else (f"{v:g}" if isinstance(v, float) else str(v)) for v in raw])
            col = Column(name, "categorical", name, None, 0, x, raw, len(raw) - len(reported))
        col.reason = untestable_reason(col, layers)
        out.append(col)
    return out


def _numeric(col):
    """A numeric view of the tested values (categorical: their level index)."""
    if col.kind == "numeric" or col.mechanism == "moisture":
        return np.asarray(col.x, dtype=float)
    _, inv = np.unique(col.x, return_inverse=True)
    return inv.astype(float)


def untestable_reason(col, layers, rows=None):
    """Why `col` cannot be tested on these rows (all, or the index `rows`), or None."""
    idx = np.arange(len(layers)) if rows is None else np.asarray(rows)
    lay = layers[idx]
    n = idx.size
    missing = sum(1 for i in idx if col.missing and _is_blank(col.raw[i]))
    if missing > MOSTLY_MISSING * n:
        return f"mostly missing ({missing} of {n} cells blank): untestable"
    x = _numeric(col)[idx]
    values = np.unique(x)
    if values.size < 2:
        shown = col.raw[idx[0]] if not _is_blank(col.raw[idx[0]]) else "blank"
        return f"constant within layers: untestable (one value, {shown}, in every row)"
    within = 0
    off_mode = 0
    for g in np.unique(lay):
        xs = x[lay == g]
        if np.unique(xs).size > 1:
            within += 1
            _, counts = np.unique(xs, return_counts=True)
            off_mode += xs.size - counts.max()
    if within == 0:
        return ("constant within layers: untestable (it varies only between layers, and the per-layer bias "
                "absorbs that)")
    if off_mode < 2:
        return "too few levels: within the layers only one row differs from the others"
    if col.kind == "categorical" and col.mechanism is None:
        k = np.unique(x).size
        if k > max(2, MAX_LEVELS_FRACTION * n):
            return f"too many levels ({k} for {n} rows): untestable"
    return None
