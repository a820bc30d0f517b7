"""The uncertainty of a run's numbers, from the run itself (one seed) or from its seeds.

One seed: the steady stage of a linear cut is split into `BLOCKS` blocks of equal travel, and the mean
force's 95 % interval is Student-t over the block means; the cut volume's, the standard error of the
steady-stage slope of V against travel; F-bar-max's, Student-t over the cycle peaks. SE = Fc l / V and
ICR = k P / SE carry the relative uncertainties of Fc and V in quadrature. This is the scatter of the
run about its own mean: the seed-to-seed scatter (packing, mesh) is not in it. Several seeds: the
Student-t 95 % interval of the seeds' values (compare/stats.py describe()).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats as _st

from .metrics import detect_cycles
from .stats import describe

BLOCKS = 5


def _t_half(values):
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    if x.size < 2:
        return math.nan
    return float(_st.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))


def block_half_width(d, f, start):
    """95 % half-width of the travel-weighted mean of f over d >= start, from BLOCKS block means."""
    d, f = np.asarray(d, float), np.asarray(f, float)
    keep = d >= start
    if keep.sum() < 2 * BLOCKS:
        return math.nan
    d, f = d[keep], f[keep]
    edges = np.linspace(d[0], d[-1], BLOCKS + 1)
    means = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (d >= lo) & (d <= hi)
        if m.sum() >= 2 and d[m][-1] > d[m][0]:
            means.append(float(np.trapezoid(f[m], d[m]) / (d[m][-1] - d[m][0])))
    return _t_half(means)


def slope_rel_error(d, v, start):
    """Relative 95 % half-width of the steady-stage slope of v against d (the cut rate of volume)."""
    d, v = np.asarray(d, float), np.asarray(v, float)
    keep = d >= start
    if keep.sum() < 4 or np.ptp(v[keep]) == 0:
        return math.nan
    fit = _st.linregress(d[keep], v[keep])
    if fit.slope == 0:
        return math.nan
    return float(_st.t.ppf(0.975, keep.sum() - 2) * fit.stderr / abs(fit.slope))


def linear_cut(result, history, steady_from_mm, drop_fraction):
    """{metric: 95 % half-width} of one linear cut (None where it cannot be estimated)."""
    out = {}
    if not history:
        return out
    d = history["displacement_mm"]
    for key, col in (("fmean_kn", "fc_kn"), ("fnormal_mean_kn", "fn_kn"), ("fside_mean_kn", "fs_kn")):
        out[key] = block_half_width(d, history[col], steady_from_mm)
    cyc = detect_cycles(history["fc_kn"], drop_fraction)
    out["fmax_kn"] = _t_half(history["fc_kn"][cyc.peaks]) if cyc.count >= 2 else math.nan
    rv = slope_rel_error(d, history["volume_cm3"], steady_from_mm)
    out["volume_cm3"] = rv * result["volume_cm3"] if math.isfinite(rv) else math.nan
    rf = out["fmean_kn"] / result["fmean_kn"] if result.get("fmean_kn") else math.nan
    rel = math.hypot(rf, rv) if math.isfinite(rf) and math.isfinite(rv) else math.nan
    for key in ("se_kwh_m3", "icr_m3_h"):
        val = result.get(key)
        out[key] = rel * val if val is not None and math.isfinite(rel) and math.isfinite(val) else math.nan
    return {k: (None if not math.isfinite(v) else v) for k, v in out.items()}


def over_seeds(values):
    """(mean, 95 % half-width, n) of one quantity over seeds."""
    s = describe([v for v in values if v is not None and math.isfinite(v)])
    return s.mean, (s.half_width if s.n >= 2 else None), s.n
