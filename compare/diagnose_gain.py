"""The gain: out-of-sample error of the baseline and of the extended model, and a permutation p-value for it.

Folds are stratified by layer (every layer keeps rows to fit its bias on). In every fold the whole diagnosis is
redone on the training rows alone: the screen (with its multiplicity adjustment), the selection of the cause
(compare/diagnose_cause.py), theta's least-squares fit; the held-out rows are then predicted by the baseline
with its training bias and by the extended model with its own. Errors are RMS of log residuals and
gain = 1 - extended / baseline. A fold that selects nothing predicts with the baseline.

The gain's p-value permutes the named column within layers (its feature and the mechanism's emulated effect move
with it: the effect of a row depends only on its layer and its level, so the simulated grid is reused and no run
is made) and redoes everything; p = (1 + #{permuted gain >= gain}) / (B + 1).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from sklearn.model_selection import StratifiedKFold

from .diagnose_cause import select
from .diagnose_fit import sse_curve
from .diagnose_screen import permutations, screen

MAX_FOLDS = 8
INNER_PERMUTATIONS = 199
GAIN_PERMUTATIONS = 99


def make_folds(layers, seed=0):
    _, counts = np.unique(layers, return_counts=True)
    k = int(min(MAX_FOLDS, counts.min()))
    if k < 2:
        return []
    skf = StratifiedKFold(n_splits=k, shuffle=True, random_state=seed)
    return [(tr, te) for tr, te in skf.split(np.zeros(len(layers)), layers)]


def cross_validate(columns, layers, r, folds, provider, alpha, seed=0, n_perm=INNER_PERMUTATIONS):
    n = len(r)
    eb, ee = np.full(n, math.nan), np.full(n, math.nan)
    picks = []
    for f, (tr, te) in enumerate(folds):
        bias = {g: float(r[tr][layers[tr] == g].mean()) for g in np.unique(layers[tr])}
        eb[te] = r[te] - np.array([bias[g] for g in layers[te]])
        ee[te] = eb[te]
        scr = screen(columns, layers, r, rows=tr, n_perm=n_perm, seed=seed + 1000 * f + 1, alpha=alpha,
                     conditional=False, details=False)
        top, mech, _ = select(scr, columns, alpha)
        pick = {"fold": f, "selected": top["covariate"] if top else None, "mechanism": mech, "theta": None}
        if mech is not None:
            col = next(c for c in columns if c.name == top["covariate"])
            got = provider(col)
            if got is not None:
                D, thetas = got
                t = int(np.argmin(sse_curve(D, r, layers, tr)))
                rr = r - D[:, t]
                be = {g: float(rr[tr][layers[tr] == g].mean()) for g in np.unique(layers[tr])}
                ee[te] = rr[te] - np.array([be[g] for g in layers[te]])
                pick["theta"] = None if math.isnan(thetas[t]) else float(thetas[t])
        picks.append(pick)
    base = float(np.sqrt(np.mean(eb ** 2)))
    ext = float(np.sqrt(np.mean(ee ** 2)))
    return {"baseline_error": base, "extended_error": ext, "gain": 1.0 - ext / base if base > 0 else 0.0,
            "folds": picks, "residuals_baseline": eb, "residuals_extended": ee}


def gain_pvalue(columns, name, layers, r, folds, provider, alpha, observed, seed=0, n_gain=GAIN_PERMUTATIONS,
                n_perm=INNER_PERMUTATIONS):
    rows = np.arange(len(r))
    rng = np.random.default_rng(seed + 7)
    col = next(c for c in columns if c.name == name)
    base = provider(col)
    perms = permutations(layers, rows, n_gain, rng)
    gains = []
    for b, perm in enumerate(perms):
        cp = dataclasses.replace(col, x=col.x[perm], raw=[col.raw[i] for i in perm], memo={})
        cols = [cp if c is col else c for c in columns]

        def prov(c, cp=cp, perm=perm):
            if c is cp:
                return None if base is None else (base[0][perm], base[1])
            return provider(c)
        gains.append(cross_validate(cols, layers, r, folds, prov, alpha, seed=seed + b + 1, n_perm=n_perm)["gain"])
    gains = np.array(gains)
    return float((1 + np.sum(gains >= observed)) / (n_gain + 1)), gains
