"""The indentation's chipping number N = F-max / (BTS d^2), d the distance from the pick to the near free face.

N is the force in units of the force that breaks a chip of size d out of the block in tension. A model whose
chips break in tension gives about one N whatever the rock's strength, so the lab's N across a study's layers
says what such a model can match at best: the values of N that lie inside several layers' confidence intervals
at once (each layer's 95 % CI of the mean F-max, over its BTS d^2).
"""
from __future__ import annotations

import math
from itertools import combinations

from .stats import describe


def chipping_number(fmax_kn, bts_mpa, edge_mm):
    """F-max / (BTS d^2), or None where an input is missing or not positive. kN, MPa and mm in; a pure number."""
    vals = (fmax_kn, bts_mpa, edge_mm)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in vals) or bts_mpa <= 0 or edge_mm <= 0:
        return None
    return fmax_kn * 1e3 / (bts_mpa * edge_mm ** 2)


def lab_chipping(study, edge_mm):
    """{layer: (N of the mean, (N of the CI's ends))} over the study's layers with indentation specimens; the CI's
    ends are None with fewer than two specimens."""
    out = {}
    for name, lay in study.layers.items():
        specimens = [s.fmax_kn for s in study.specimens_of(name)]
        if not specimens:
            continue
        d = describe(specimens)
        ci = tuple(chipping_number(x, lay.bts_mpa, edge_mm) for x in d.ci95)
        out[name] = (chipping_number(d.mean, lay.bts_mpa, edge_mm), ci if None not in ci else None)
    return out


def uniform_windows(lab):
    """The most layers one N can put inside their CIs, and where: [(layers inside, (N low, N high))], every window
    of that largest count, from `lab_chipping`'s output. Empty when no layer has a CI."""
    cis = {k: ci for k, (_, ci) in lab.items() if ci is not None}
    for k in range(len(cis), 0, -1):
        found = []
        for names in combinations(cis, k):
            lo, hi = max(cis[n][0] for n in names), min(cis[n][1] for n in names)
            if lo <= hi:
                found.append((list(names), (lo, hi)))
        if found:
            return found
    return []


def leave_one_out(study, edge_mm):
    """Two one-parameter baselines a solver's F-max should beat, each fitted on the other layers and predicting
    the one left out: {layer: {"measured_kn", "constant_n_kn", "constant_f_kn"}}. constant_n: the other layers'
    mean chipping number times this layer's BTS d^2 (F-max scales with the tensile strength); constant_f: the
    other layers' mean F-max (F-max ignores the rock). Layers without specimens take no part."""
    lab = {k: n for k, (n, _) in lab_chipping(study, edge_mm).items()}
    fmax = {k: n * study.layer(k).bts_mpa * edge_mm ** 2 / 1e3 for k, n in lab.items()}   # the mean F-max back
    out = {}
    for name in lab:
        rest = [k for k in lab if k != name]
        if not rest:
            continue
        n_rest = sum(lab[k] for k in rest) / len(rest)
        out[name] = {"measured_kn": fmax[name],
                     "constant_n_kn": n_rest * study.layer(name).bts_mpa * edge_mm ** 2 / 1e3,
                     "constant_f_kn": sum(fmax[k] for k in rest) / len(rest)}
    return out


def tensile_scaling(study, on="layers"):
    """Does the lab's F-max scale with BTS, as a model whose chips break in tension makes it? The slope b of
    log F-max = a + b log BTS by least squares (statsmodels), over the layers' mean F-max (on="layers") or over
    every specimen (on="specimens": more points, but a layer's specimens share one BTS, so its 95 % CI is too
    narrow if the layers differ by more than their BTS says). Returns {"exponent", "ci95", "p_exponent_1"
    (the two-sided p-value of b = 1), "n"}, or None with fewer than three points or one BTS only."""
    import numpy as np
    import statsmodels.api as sm
    f, bts = [], []
    for name, lay in study.layers.items():
        specimens = [s.fmax_kn for s in study.specimens_of(name)]
        if not specimens:
            continue
        vals = specimens if on == "specimens" else [describe(specimens).mean]
        f += vals
        bts += [lay.bts_mpa] * len(vals)
    if len(f) < 3 or len(set(bts)) < 2:
        return None
    fit = sm.OLS(np.log(f), sm.add_constant(np.log(bts))).fit()
    lo, hi = fit.conf_int(0.05)[1]
    return {"exponent": float(fit.params[1]), "ci95": (float(lo), float(hi)),
            "p_exponent_1": float(fit.t_test(([0.0, 1.0], 1.0)).pvalue), "n": len(f)}
