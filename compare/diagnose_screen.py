"""The screen: which column explains the residual r = log(measured / predicted) beyond a bias per layer.

For each testable column, the within-layer regression r ~ C(layer) + feature (numeric, or a mechanism's feature)
or r ~ C(layer) + C(column) (categorical: contrasts against its most common level) gives an effect with its 95 %
interval (statsmodels OLS) and a t or F test. Multiplicity over all columns screened: Westfall-Young single-step
minP (= maxT on a common scale for t and F tests) with the residuals permuted within layers after the layer bias
is removed, never the raw data: the rows of a layer share a simulated prediction, so only their within-layer
residuals are exchangeable. After the strongest column, the rest are screened again conditionally on it (its
effect removed; Freedman-Lane permutation of the remaining residuals). Columns correlated with another beyond
CONFOUNDED (within layers) are reported as confounded with it.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize, special, stats

from .diagnose_columns import untestable_reason

CONFOUNDED = 0.8
N_PERMUTATIONS = 999


def within(values, layers):
    """`values` (n or n x k) with each layer's mean removed."""
    v = np.array(values, dtype=float, copy=True)
    for g in np.unique(layers):
        m = layers == g
        v[m] -= v[m].mean(axis=0)
    return v


def design(col, layers, rows):
    """The within-layer-centred design of a column on `rows`: an orthonormal basis Q (n x q), and the raw
    centred matrix with its level names (categorical) for the effect."""
    lay = layers[rows]
    if col.kind == "numeric" or col.mechanism is not None:
        X = np.asarray(col.x, dtype=float)[rows][:, None]
        names = ["__slope__"]
    else:
        x = col.x[rows]
        levels, counts = np.unique(x, return_counts=True)
        ref = levels[np.argmax(counts)]
        lv_names = [lv for lv in levels if lv != ref]
        X = np.column_stack([(x == lv).astype(float) for lv in lv_names])
        names = [f"level:{lv}" for lv in lv_names]
    Xc = within(X, lay)
    u, s, _ = np.linalg.svd(Xc, full_matrices=False)
    keep = s > 1e-9 * max(s.max(), 1e-300)
    return u[:, keep], Xc, names


def _pvalues(Q, E, df):
    """Parametric p-values of the column with basis Q for each row of E (residual vectors, within-layer centred)."""
    q = Q.shape[1]
    proj = E @ Q                                   # (B, q)
    ssr = (proj ** 2).sum(axis=1)
    sse = np.maximum((E ** 2).sum(axis=1) - ssr, 1e-300)
    F = (ssr / q) / (sse / df)
    return special.fdtrc(q, df, F)                 # the F distribution's survival function (a fast ufunc)


def permutations(layers, rows, n, rng):
    """`n` within-layer permutations of `rows` (as index arrays into rows' positions)."""
    lay = layers[rows]
    out = np.tile(np.arange(rows.size), (n, 1))
    for g in np.unique(lay):
        idx = np.flatnonzero(lay == g)
        out[:, idx] = idx[np.argsort(rng.random((n, idx.size)), axis=1)]
    return out


def association(a, b):
    """|correlation| between two designs (within layers): the largest canonical correlation."""
    if a.shape[1] == 0 or b.shape[1] == 0:
        return 0.0
    s = np.linalg.svd(a.T @ b, compute_uv=False)
    return float(min(1.0, s.max()))


def screen(columns, layers, r, rows=None, n_perm=N_PERMUTATIONS, seed=0, alpha=0.05, conditional=True,
           details=True):
    """Screen `columns` on the residuals `r` (all rows, or the index `rows`).

    Returns {"entries": [per column dict], "top": name or None, "significant": bool, "critical_p": the
    permutation minP's alpha-quantile, "sigma": the residual scatter after the layer bias, "df"}.
    With details=False (the cross-validation's inner screens) only what selection needs is computed.
    """
    rows = np.arange(len(r)) if rows is None else np.asarray(rows)
    lay = layers[rows]
    n_layers = np.unique(lay).size
    e = within(np.asarray(r, dtype=float)[rows], lay)
    rng = np.random.default_rng(seed)
    perms = permutations(layers, rows, n_perm, rng)
    E = e[perms]                                                    # (B, n)
    entries, bases = [], {}
    rows_key = rows.tobytes()
    for col in columns:
        if rows_key not in col.memo:             # the design depends on the column and the rows, not on r
            reason = col.reason or (None if rows.size == len(r) else untestable_reason(col, layers, rows))
            basis = None
            if reason is None:
                Q, Xc, names = design(col, layers, rows)
                df = rows.size - n_layers - Q.shape[1]
                if Q.shape[1] == 0 or df < 2:
                    reason = f"too few rows for its {len(names)} contrast(s): untestable"
                else:
                    basis = (Q, df, Xc, names)
            col.memo[rows_key] = (reason, basis)
        reason, basis = col.memo[rows_key]
        entry = {"covariate": col.name, "kind": col.kind, "feature": col.feature, "mechanism": col.mechanism,
                 "testable": reason is None}
        if reason is None:
            bases[col.name] = basis
        else:
            entry["reason"] = reason
        entries.append(entry)
    testable = [en for en in entries if en["testable"]]
    sigma_df = rows.size - n_layers
    sigma = math.sqrt(float(e @ e) / sigma_df) if sigma_df > 0 else math.nan
    result = {"entries": entries, "top": None, "significant": False, "critical_p": None, "sigma": sigma,
              "df": sigma_df, "n_permutations": n_perm}
    if not testable:
        return result
    p_obs = {}
    p_perm = []
    for en in testable:
        Q, df, _, _ = bases[en["covariate"]]
        p_obs[en["covariate"]] = float(_pvalues(Q, e[None, :], df)[0])
        p_perm.append(_pvalues(Q, E, df))
    P = np.vstack(p_perm)                                           # (m, B)
    minp = P.min(axis=0)
    for j, en in enumerate(testable):
        p = p_obs[en["covariate"]]
        en["p_parametric"] = p
        en["p"] = float((1 + np.sum(P[j] <= p)) / (n_perm + 1))
        en["p_adjusted"] = float((1 + np.sum(minp <= p)) / (n_perm + 1))
        Xc = bases[en["covariate"]][2]
        en["sign"] = int(np.sign(Xc[:, 0] @ e)) if Xc.shape[1] == 1 else 0
    result["critical_p"] = float(np.quantile(minp, alpha))
    top = min(testable, key=lambda en: (en["p_parametric"], en["covariate"]))
    result["top"] = top["covariate"]
    result["significant"] = top["p_adjusted"] < alpha
    # confounding (within layers), among the testable columns
    for en in testable:
        Qa = bases[en["covariate"]][0]
        conf = [o["covariate"] for o in testable if o is not en and
                association(Qa, bases[o["covariate"]][0]) > CONFOUNDED]
        if conf:
            en["confounded_with"] = conf
    if details:
        for en in testable:
            en.update(effect_of(bases[en["covariate"]], e))
    if conditional and len(testable) > 1:
        Qt = bases[top["covariate"]][0]
        # Freedman-Lane: permute the residuals of the model with the top column (within layers), then remove
        # the top column's part again, as the fit with both columns does
        e2 = e - Qt @ (Qt.T @ e)
        E2 = e2[perms]
        E2 = E2 - (E2 @ Qt) @ Qt.T
        rest = [en for en in testable if en is not top]
        P2, p2 = [], {}
        for en in rest:
            Q, df, _, _ = bases[en["covariate"]]
            Qc = Q - Qt @ (Qt.T @ Q)                                # the column's part not explained by the top
            u, s, _ = np.linalg.svd(Qc, full_matrices=False)
            keep = s > 1e-6
            dfc = df - Qt.shape[1]
            if not keep.any() or dfc < 2:
                en["p_conditional"] = None
                continue
            Qc = u[:, keep]
            p2[en["covariate"]] = float(_pvalues(Qc, e2[None, :], dfc)[0])
            P2.append((en, _pvalues(Qc, E2, dfc)))
        if P2:
            minp2 = np.vstack([p for _, p in P2]).min(axis=0)
            for en, _ in P2:
                p = p2[en["covariate"]]
                en["given"] = top["covariate"]
                en["p_conditional"] = p
                en["p_conditional_adjusted"] = float((1 + np.sum(minp2 <= p)) / (n_perm + 1))
    return result


def effect_of(basis, e):
    """The effect (slope per unit of the feature, or the largest contrast) with its 95 % interval, by OLS on the
    within-layer-centred data (the residual degrees of freedom counting the layer means removed)."""
    import statsmodels.api as sm
    Q, df, Xc, names = basis
    fit = sm.OLS(e, Xc).fit()
    scale = float(fit.ssr / df)
    cov = np.linalg.pinv(Xc.T @ Xc) * scale
    tq = stats.t.ppf(0.975, df)
    params = np.asarray(fit.params, dtype=float)
    j = int(np.argmax(np.abs(params)))
    b = float(params[j])
    se = float(math.sqrt(max(cov[j, j], 0.0)))
    out = {"effect": b, "ci95": [b - tq * se, b + tq * se], "se": se}
    if names[0] == "__slope__" or len(names) == 1 and not str(names[0]).startswith("level:"):
        out["effect_is"] = "slope: d log(force) / d feature"
    else:
        out["effect_is"] = f"log-ratio of level {names[j][len('level:'):]!r} to the most common level"
    return out


def detectable_slope(Q_or_xc, sigma, df, critical_p, power=0.8):
    """The smallest slope (per unit of the feature) the screen detects with `power`, for a numeric column with
    within-layer-centred feature xc, under the observed scatter sigma and the screen's critical p (the
    permutation minP's alpha-quantile: multiplicity included). Noncentral t."""
    xc = np.asarray(Q_or_xc, dtype=float).ravel()
    sxx = float(xc @ xc)
    if not (sxx > 0 and sigma > 0 and critical_p):
        return math.nan
    tc = stats.t.isf(critical_p / 2.0, df)

    def pw(beta):
        ncp = beta * math.sqrt(sxx) / sigma
        return stats.nct.sf(tc, df, ncp) + stats.nct.cdf(-tc, df, ncp) - power

    hi = 1.0 * sigma / math.sqrt(sxx)
    while pw(hi) < 0:
        hi *= 2.0
    return float(optimize.brentq(pw, 0.0, hi))
