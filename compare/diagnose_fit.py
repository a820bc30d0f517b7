"""Fitting a mechanism's theta to the residuals, with the layer bias.

With D[i, t] the emulated effect of the mechanism on row i at theta_t (compare/diagnose_sim.py), the extended
model's residual is r_i - D[i, t] - b_layer; b_layer is its layer mean. theta is the least-squares value over a
fine grid of the declared range (refined by a parabola through its neighbours), and its 95 % interval is the
profile-likelihood set SSE(theta) <= SSE_min + s^2 F(0.95; 1, df), with s^2 = SSE_min / df plus the emulator's
error variance (carried into the residual variance). A theta at the range's end gives a one-sided interval there.
The scale lambda (the data's effect over the mechanism's, r ~ b_layer + lambda D) checks the magnitude; it is the
only fit for a mechanism without a theta (confinement).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from .diagnose_screen import within


def sse_curve(D, r, layers, rows):
    lay = layers[rows]
    E = within(r[rows][:, None] - D[rows], lay)
    return (E ** 2).sum(axis=0)


def best_index(sse):
    return int(np.argmin(sse))


def fit_theta(D, thetas, r, layers, rows=None, emulator_var=0.0):
    rows = np.arange(len(r)) if rows is None else np.asarray(rows)
    n_layers = np.unique(layers[rows]).size
    df = rows.size - n_layers - 1
    sse = sse_curve(D, r, layers, rows)
    t = best_index(sse)
    out = {"df": df, "sse_min": float(sse[t]), "index": t}
    if len(thetas) == 1 or math.isnan(thetas[0]):
        out.update(theta=None, theta_ci95=None)
    else:
        theta = float(thetas[t])
        if 0 < t < len(thetas) - 1:                     # parabola through the neighbours
            y0, y1, y2 = sse[t - 1], sse[t], sse[t + 1]
            den = y0 - 2 * y1 + y2
            if den > 0:
                theta += 0.5 * (y0 - y2) / den * (thetas[1] - thetas[0])
        s2 = sse[t] / max(df, 1) + emulator_var
        limit = sse[t] + s2 * stats.f.ppf(0.95, 1, max(df, 1))
        lo = t
        while lo > 0 and sse[lo - 1] <= limit:
            lo -= 1
        hi = t
        while hi < len(thetas) - 1 and sse[hi + 1] <= limit:
            hi += 1
        out.update(theta=theta, theta_ci95=[float(thetas[lo]), float(thetas[hi])],
                   at_bound=t in (0, len(thetas) - 1))
    out["scale"] = scale_of(D[:, t], r, layers, rows)
    return out


def scale_of(d, r, layers, rows):
    """lambda in r = b_layer + lambda d (within layers), with its 95 % interval; 1 = the mechanism's magnitude."""
    import statsmodels.api as sm
    lay = layers[rows]
    x = within(d[rows], lay)
    y = within(r[rows], lay)
    if not np.any(np.abs(x) > 0):
        return None
    fit = sm.OLS(y, x[:, None]).fit()
    df = rows.size - np.unique(lay).size - 1
    se = math.sqrt(fit.ssr / df / float(x @ x))
    lam = float(fit.params[0])
    q = stats.t.ppf(0.975, df)
    return {"lambda": lam, "ci95": [lam - q * se, lam + q * se]}


def extended_residuals(D, t, r, layers, rows=None):
    """Residuals of the extended model at theta index t, with its own layer bias (fitted on `rows`)."""
    rows = np.arange(len(r)) if rows is None else np.asarray(rows)
    rr = r - D[:, t]
    bias = {g: float(rr[rows][layers[rows] == g].mean()) for g in np.unique(layers[rows])}
    return rr - np.array([bias[g] for g in layers]), bias
