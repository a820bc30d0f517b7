"""`rockcut diagnose`: from measured data to the cause of the misfit, the extended model and its out-of-sample gain.

1. Baseline: every row predicted by the calibrated base model, all mechanisms off (one run per layer and seed).
2. Residuals r = log(measured / predicted); the per-layer misfit (measured mean and its 95 % CI against the
   prediction) and a bias per layer, so that the base model's calibration error is not mistaken for an effect.
3. The screen of every candidate column (compare/diagnose_screen.py), the cause (compare/diagnose_cause.py).
4. The extension: the cause's mechanism switched on, theta fitted over a simulated grid (compare/diagnose_sim.py,
   compare/diagnose_fit.py) and checked with a few runs at the fitted theta.
5. The gain out of sample, with selection redone in every fold, and its permutation p-value
   (compare/diagnose_gain.py); the smallest effect the data could have revealed (80 % power).
Writes DIR/diagnosis.json and DIR/diagnosis.html (compare/diagnose_report.py). See docs/diagnosis.md.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
from scipy import stats as st

from .case import load_specimens, load_study, with_model
from .conditions import check_supported
from .diagnose_cause import select
from .diagnose_columns import build_columns
from .diagnose_fit import extended_residuals, fit_theta
from .diagnose_gain import cross_validate, gain_pvalue, make_folds, GAIN_PERMUTATIONS
from .diagnose_screen import N_PERMUTATIONS, design, detectable_slope, screen, within
from .diagnose_sim import Simulator, fine_thetas
from .errors import RockcutError
from .provenance import input_hash, provenance, utc_now
from .runner import check_run_args, solver_module, write_json
from .stats import describe

POWER = 0.8


def _check_out(out, key, overwrite):
    """--out: a folder, and not one holding another analysis (another run, or a diagnosis of other inputs)."""
    if out.exists() and not out.is_dir():
        raise RockcutError(f"--out {out}: exists and is not a folder")
    if overwrite or not out.is_dir():
        return
    for name in ("result.json", "lab.json", "reconcile.json", "report.json"):
        if (out / name).is_file():
            raise RockcutError(f"--out {out}: holds a {name}, not a diagnosis: choose another folder, or --overwrite")
    try:
        held = json.loads((out / "diagnosis.json").read_text())
    except (OSError, ValueError):
        return
    if (held.get("provenance") or {}).get("input_hash") != key:
        raise RockcutError(f"--out {out}: holds a diagnosis of other inputs ({held.get('measured')}, "
                           f"{held.get('method')}): choose another folder, or --overwrite")


def _write_partial(out, sim, key, started, phase):
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "diagnosis.json", {
        "interrupted": True, "partial": f"interrupted during {phase}: no verdict; the runs that finished are "
                                        "cached, and the same command resumes from them",
        "runs": dict(sim.counts), "provenance": provenance(None, key, started)})


def default_repeats(method):
    return 3 if method == "dem" else 1          # demcut is stochastic (its packing), femcut deterministic


def diagnose(study_dir, measured, method, fidelity, out_dir, *, scheduler=None, workers=None, alpha=0.05, seed=0,
             repeats=None, client=None, progress=True, n_perm=N_PERMUTATIONS, n_gain=GAIN_PERMUTATIONS, log=print,
             write=True, overwrite=False, model=None):
    """`model`: {key: value} of setups.toml's [model] switches to replace (the --model options)."""
    t0 = time.monotonic()
    started = utc_now()
    if not (isinstance(alpha, float) and 0.0 < alpha < 0.5):
        raise RockcutError(f"--alpha {alpha!r}: expected a level in (0, 0.5)")
    check_run_args(method, "indentation", None, seed)
    repeats = default_repeats(method) if repeats is None else repeats
    if not (isinstance(repeats, int) and 1 <= repeats <= 20):
        raise RockcutError(f"--repeats {repeats!r}: expected an integer in [1, 20]")
    study = with_model(load_study(study_dir), model)
    study.test_setup("indentation", fidelity)
    specimens = load_specimens(measured, study.layers, unknown_columns="keep")
    switches = {"model": dict(study.model_overrides)} if study.model_overrides else {}  # none: the hash as before
    key = input_hash(study=str(Path(study_dir).resolve()), measured=Path(measured).read_text(), method=method,
                     fidelity=fidelity, alpha=alpha, seed=seed, repeats=repeats, **switches)
    if write:
        _check_out(Path(out_dir), key, overwrite)
    if len(specimens) < 4:
        raise RockcutError(f"{measured}: {len(specimens)} rows: a diagnosis needs at least 4")
    solver = solver_module(method)
    pick_r = study.setups["pick"]["tip_radius_mm"]
    layers = np.array([s.layer for s in specimens])
    layer_names = [lay for lay in study.layers if lay in set(layers)]
    y = np.log(np.array([s.fmax_kn for s in specimens]))
    columns = build_columns(specimens, pick_r)
    log(f"diagnose: {len(specimens)} rows, {len(layer_names)} layer(s) ({', '.join(layer_names)}), "
        f"{len(columns)} candidate column(s): " + ", ".join(f"{c.name} ({c.kind})" for c in columns))
    sim = Simulator(study, method, fidelity, seed, repeats, scheduler, workers, client, progress)
    try:
        base = sim.baseline(layer_names)
    except KeyboardInterrupt:
        if write:
            _write_partial(Path(out_dir), sim, key, started, "the baseline runs")
        raise
    try:
        pred = np.array([base[g]["log_mean"] for g in layers])
        r = y - pred
        misfit = layer_misfit(specimens, layers, layer_names, base, r)
        scr = screen(columns, layers, r, n_perm=n_perm, seed=seed, alpha=alpha)
        detect = detectable(columns, layers, r, scr, alpha, seed)
        top, mech, why = select(scr, columns, alpha)
        supported = _supported(method, solver)
        ext = None
        grid_cache = {}

        def provider(col):
            if col.mechanism not in supported:
                return None
            if col.name not in grid_cache:
                grid = sim.grid(col, specimens, base)
                th = fine_thetas(col.mechanism)
                grid_cache[col.name] = (grid.matrix(layers, th), th)
            return grid_cache[col.name]

        if mech is not None and mech in supported:
            ext = extend(sim, provider, columns, top, mech, specimens, layers, r, base)
        elif mech is not None:
            why += f"; method {method} ({solver.__name__}) cannot model {mech} yet: no extension"
        cause = None
        if top is not None:
            cause = {"covariate": top["covariate"], "feature": top["feature"], "mechanism": mech if ext else None,
                     "direction": "raises" if top.get("sign", 0) > 0 else "lowers" if top.get("sign", 0) < 0 else None,
                     "effect": top.get("effect"), "effect_ci95": top.get("ci95"),
                     "theta": ext["theta"] if ext else None, "theta_ci95": ext["theta_ci95"] if ext else None,
                     "theta_name": ext["theta_name"] if ext else None, "p_adjusted": top["p_adjusted"], "why": why}
            if mech is not None and ext is None:
                cause["mechanism_unmodelled"] = mech
        folds = make_folds(layers, seed)
        if folds:
            cv = cross_validate(columns, layers, r, folds, provider, alpha, seed)
            gain_p, null_gains = None, None
            if cause is not None and cause["mechanism"] is not None:
                gain_p, null_gains = gain_pvalue(columns, cause["covariate"], layers, r, folds, provider, alpha,
                                                 cv["gain"], seed, n_gain)
        else:
            cv = {"baseline_error": None, "extended_error": None, "gain": None, "folds": []}
            gain_p = None
    except KeyboardInterrupt:
        if write:
            _write_partial(Path(out_dir), sim, key, started, "the extension's runs")
        raise
    finally:
        sim.close()
    wall = time.monotonic() - t0
    runs = {"baseline": sim.counts["baseline"], "extension": sim.counts["extension"] + sim.counts["check"],
            "extension_grid": sim.counts["extension"], "extension_check": sim.counts["check"],
            "cached": sim.counts["cached"], "calibrations": sim.counts["calibrations"]}
    report = {
        "verdict": None,
        "study": str(study.folder), "measured": str(measured), "method": method, "fidelity": fidelity,
        "alpha": alpha, "seed": seed, "repeats": repeats, "n_rows": len(specimens), "layers": layer_names,
        "columns": [{"covariate": c.name, "kind": c.kind, "feature": c.feature, "mechanism": c.mechanism,
                     "missing": c.missing, "testable": c.testable} for c in columns],
        "per_layer": misfit["per_layer"], "misfit_test": misfit["test"],
        "residual_sigma_log": scr["sigma"],
        "cause": cause, "cause_note": why,
        "grids_simulated": {name: g.n_runs for name, g in sim.grids.items()},
        "screen": [_public(e) for e in scr["entries"]],
        "screen_method": {"test": "within-layer OLS (t for a feature, F for a categorical column's contrasts)",
                          "multiplicity": "Westfall-Young single-step minP over all screened columns, residuals "
                                          "permuted within layers after the layer bias",
                          "n_permutations": n_perm, "critical_p": scr["critical_p"]},
        "extension": ext and {k: v for k, v in ext.items() if k not in ("D", "t", "pred_ext")},
        "baseline_error": cv["baseline_error"], "extended_error": cv["extended_error"], "gain": cv["gain"],
        "gain_p": gain_p, "cross_validation": {"folds": len(folds), "selections": cv["folds"],
                                               "gain_permutations": n_gain if gain_p is not None else 0},
        "detectable_effect": detect,
        "runs": runs, "wall_s": wall,
        "provenance": provenance(solver, key, started),
    }
    report["verdict"] = verdict(report)
    rows = [{"layer": s.layer, "specimen": s.specimen, "measured_kn": s.fmax_kn,
             "predicted_kn": math.exp(p), "predicted_with_bias_kn": math.exp(p + misfit["bias"][s.layer]),
             "extended_kn": math.exp(float(ext["pred_ext"][i])) if ext else None}
            for i, (s, p) in enumerate(zip(specimens, pred))]
    report["rows"] = rows
    if write:
        out = Path(out_dir)
        if out.exists() and not out.is_dir():
            raise RockcutError(f"--out {out}: exists and is not a folder")
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "diagnosis.json", report)
        from .diagnose_report import write_html
        write_html(out / "diagnosis.html", report, columns, layers, r)
        log(report["verdict"])
        log(f"wrote {out}/diagnosis.json and {out}/diagnosis.html ({runs['baseline']} baseline and "
            f"{runs['extension']} extension run(s), {runs['cached']} cached, {wall:.1f} s)")
    return report


def _supported(method, solver):
    out = set()
    for name in getattr(solver, "MECHANISMS", {}):
        try:
            check_supported(method, solver, {name: None})
            out.add(name)
        except RockcutError:
            pass
    return out


def _public(e):
    keep = ("covariate", "kind", "feature", "mechanism", "testable", "reason", "effect", "effect_is", "ci95", "se", "p",
            "p_parametric", "p_adjusted", "confounded_with", "given", "p_conditional", "p_conditional_adjusted")
    return {k: e[k] for k in keep if k in e}


def layer_misfit(specimens, layers, names, base, r):
    """Per layer: measured mean with its 95 % CI against the prediction, and the log bias with its interval (the
    specimens' scatter and the seeds' scatter of the prediction)."""
    out, bias = [], {}
    for g in names:
        m = layers == g
        d = describe([s.fmax_kn for s, k in zip(specimens, m) if k])
        rg = r[m]
        b = float(rg.mean())
        bias[g] = b
        var = (rg.var(ddof=1) / rg.size if rg.size > 1 else math.nan) + base[g]["var_log_mean"]
        q = st.t.ppf(0.975, rg.size - 1) if rg.size > 1 else math.nan
        p_kn = math.exp(base[g]["log_mean"])
        lo, hi = d.ci95
        out.append({"layer": g, "n": d.n, "measured_mean_kn": d.mean, "measured_ci95_kn": list(d.ci95),
                    "measured_cv": d.cv, "predicted_kn": p_kn, "predicted_seeds_kn": base[g]["fmax_kn"],
                    "ratio": d.mean / p_kn, "log_bias": b,
                    "log_bias_ci95": [b - q * math.sqrt(var), b + q * math.sqrt(var)],
                    "outside_ci": bool(not (lo <= p_kn <= hi)) if math.isfinite(lo) else None})
    # are the layer biases zero? F = sum n_l b_l^2 / L over the within-layer variance
    e = within(r, layers)
    df = len(r) - len(names)
    s2 = float(e @ e) / df if df > 0 else math.nan
    F = sum(row["n"] * row["log_bias"] ** 2 for row in out) / len(names) / s2 if s2 and s2 > 0 else math.nan
    p = float(st.f.sf(F, len(names), df)) if math.isfinite(F) else None
    return {"per_layer": out, "bias": bias,
            "test": {"question": "is the base model's miss (a bias per layer) larger than the specimens' scatter?",
                     "F": F, "df": [len(names), df], "p": p}}


def detectable(columns, layers, r, scr, alpha, seed):
    """The smallest effect with 80 % power per testable numeric feature, under the observed scatter and the
    screen's own multiplicity (noncentral t at the permutation minP's critical p), checked by simulating the
    screen at that effect for the mechanism columns."""
    testable = {e["covariate"]: e for e in scr["entries"] if e["testable"]}
    if not testable or scr["critical_p"] is None:
        return {"power": POWER, "alpha": alpha, "by_column": {},
                "note": "no column can be tested within the layers: the data could reveal no effect of any"}
    rows = np.arange(len(r))
    n_layers = np.unique(layers).size
    by = {}
    for col in columns:
        if col.name not in testable or not (col.kind == "numeric" or col.mechanism is not None):
            continue
        _, Xc, _ = design(col, layers, rows)[0:3]
        xc = Xc[:, 0]
        beta = detectable_slope(xc, scr["sigma"], len(r) - n_layers - 1, scr["critical_p"], POWER)
        rng_x = float(np.ptp(col.x))
        sign = col.sign or 1                         # a mechanism's effect has its sign; another column's either
        entry = {"feature": col.feature, "mechanism": col.mechanism, "slope": sign * beta,
                 "pct_per_unit": math.expm1(sign * beta) * 100, "pct_over_range": math.expm1(sign * beta * rng_x) * 100,
                 "feature_range": [float(np.min(col.x)), float(np.max(col.x))]}
        if col.mechanism is not None and math.isfinite(beta):
            sim = simulated_detectable(columns, layers, col, xc, beta, scr["sigma"], alpha, seed)
            entry.update(sim)
        by[col.name] = entry
    return {"power": POWER, "alpha": alpha, "sigma_log": scr["sigma"], "by_column": by,
            "note": "slope: the smallest d log(force) / d feature detected with 80 % power by this screen "
                    "(multiplicity included), by noncentral t; pct_over_range: the same as a change of the force "
                    "over the column's observed range; *_simulated: the same found by simulating the screen (it "
                    "must also rank the column first), for the mechanism columns, with the mechanism's sign"}


def simulated_power(columns, layers, col, xc, beta, noise, alpha, seed):
    """Share of the datasets (effect beta on col's feature plus the noise draws, within layers) in which the
    screen names col."""
    hits = 0
    for k, z in enumerate(noise):
        rr = beta * xc + z
        scr = screen(columns, layers, rr, n_perm=199, seed=seed + k, alpha=alpha, conditional=False, details=False)
        hits += scr["significant"] and scr["top"] == col.name
    return hits / len(noise)


def simulated_detectable(columns, layers, col, xc, beta0, sigma, alpha, seed, n_sim=100, steps=5):
    """The smallest slope (of the mechanism's sign) at which the simulated screen names col in 80 % of the
    datasets (normal noise of the observed sigma, the same draws at every slope), by bisection from the
    noncentral-t value; and the simulated power at that value."""
    rng = np.random.default_rng(seed + 11)
    noise = rng.normal(0.0, sigma, (n_sim, xc.size))
    sign = col.sign or 1
    p0 = simulated_power(columns, layers, col, xc, sign * beta0, noise, alpha, seed)
    lo, hi = (beta0, 2.0 * beta0) if p0 < POWER else (0.5 * beta0, beta0)
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if simulated_power(columns, layers, col, xc, sign * mid, noise, alpha, seed) >= POWER:
            hi = mid
        else:
            lo = mid
    rng_x = float(np.ptp(col.x))
    return {"power_simulated_at_slope": p0, "slope_simulated": sign * hi,
            "pct_per_unit_simulated": math.expm1(sign * hi) * 100,
            "pct_over_range_simulated": math.expm1(sign * hi * rng_x) * 100, "n_simulated": n_sim}


def extend(sim, provider, columns, top, mech, specimens, layers, r, base):
    col = next(c for c in columns if c.name == top["covariate"])
    D, thetas = provider(col)
    grid = sim.grids[col.name]
    loo = grid.loo_error()
    fit = fit_theta(D, thetas, r, layers, emulator_var=loo ** 2)
    checks = sim.check(grid, fit["theta"], specimens)
    check_err = float(np.sqrt(np.mean([c["log_error"] ** 2 for c in checks]))) if checks else None
    # the emulator's error variance carried into theta's interval: measured by the runs at the fitted theta
    # where there are any, else the (conservative, linear) leave-one-out error over the grid
    emulator_var = (check_err if check_err is not None else loo) ** 2
    fit = fit_theta(D, thetas, r, layers, emulator_var=emulator_var)
    t = fit["index"]
    res, bias = extended_residuals(D, t, r, layers)
    pred_base = np.array([base[g]["log_mean"] for g in layers])
    pred_ext = pred_base + D[:, t] + np.array([bias[g] for g in layers])
    from .inputs import MECHANISMS
    th = MECHANISMS[mech].theta
    return {"mechanism": mech, "covariate": col.name, "theta": fit["theta"], "theta_ci95": fit["theta_ci95"],
            "theta_name": th.name if th else None, "theta_unit": th.unit if th else None,
            "theta_range": [th.low, th.high] if th else None, "theta_at_bound": fit.get("at_bound"),
            "scale": fit["scale"], "in_sample_error": float(np.sqrt(np.mean(res ** 2))),
            "layer_bias": bias, "grid": grid.record(), "emulator_loo_error": loo, "check_runs": checks,
            "emulator_check_error": check_err, "emulator_error_used": math.sqrt(emulator_var), "D": D, "t": t, "pred_ext": pred_ext}


def verdict(rep):
    """The verdict in one sentence."""
    c = rep["cause"]
    worst = max(rep["per_layer"], key=lambda p: abs(math.log(p["ratio"])))
    off = (1.0 / worst["ratio"] - 1.0) * 100
    t = rep["misfit_test"]
    miss = (f"the base model's largest miss is layer {worst['layer']}, predicted {abs(off):.0f} % too "
            f"{'high' if off > 0 else 'low'} ({worst['predicted_kn']:.2f} kN against a measured mean of "
            f"{worst['measured_mean_kn']:.2f} kN"
            + (", outside the specimens' 95 % CI)" if worst["outside_ci"] else ", inside the specimens' 95 % CI)"))
    if t["p"] is not None:
        larger = t["p"] < rep["alpha"]
        miss += (f"; over the {len(rep['per_layer'])} layer(s) the misses are {'' if larger else 'not '}larger "
                 f"than the specimens' scatter (F test, p {t['p']:.2g})")
    if c is None:
        untestable = [e for e in rep["screen"] if not e["testable"]]
        why = rep["cause_note"]
        if not any(e["testable"] for e in rep["screen"]):
            why = "every candidate column is untestable (" + "; ".join(
                sorted({e["reason"].split(":")[0].split(" (")[0] for e in untestable})) + "), so no effect could have been revealed"
        else:
            shown = [f"{k} {v.get('pct_over_range_simulated', v['pct_over_range']):.0f} %"
                     for k, v in rep["detectable_effect"]["by_column"].items() if v["mechanism"]]
            if shown:
                why += ("; the smallest effects it could have revealed (80 % power, over each column's range): "
                        + ", ".join(shown))
        return f"No cause: {why}; {miss}."
    if c["mechanism"] is None:
        return (f"{c['covariate']} explains the residual (p adjusted {c['p_adjusted']:.3g}) but names no mechanism "
                f"({c['why']}); {miss}.")
    theta = ""
    if c["theta"] is not None:
        theta = (f", {c['theta_name']} {c['theta']:.3g} (95 % CI {c['theta_ci95'][0]:.3g} to "
                 f"{c['theta_ci95'][1]:.3g})")
    gain = "" if rep["gain"] is None else (f"; out of sample the error falls by {rep['gain'] * 100:.0f} %"
                                           + ("" if rep["gain_p"] is None else f" (p {rep['gain_p']:.3g})"))
    return (f"Cause: {c['covariate']} through {c['mechanism']} ({c['direction']} the force, p adjusted "
            f"{c['p_adjusted']:.3g}){theta}{gain}; {miss}.")
