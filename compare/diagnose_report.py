"""DIR/diagnosis.html, readable on its own: the verdict in one sentence, the per-layer misfit, then plots
(matplotlib, embedded as base64 PNG): the residual against each candidate column, measured against predicted
before and after the extension, and the effect sizes with their intervals."""
from __future__ import annotations

import base64
import html
import io
import math

import numpy as np

from .diagnose_screen import within


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=72)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return "<img alt='plot' src='data:image/png;base64," + base64.b64encode(buf.getvalue()).decode() + "'>"


def _fmt(v, spec=".3g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x, spec) for x in v) + "]"
    if isinstance(v, float):
        return format(v, spec)
    return html.escape(str(v))


def _residual_plots(columns, layers, r):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    e = within(r, layers)
    n = len(columns)
    if n == 0:
        return ""
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
    names = list(dict.fromkeys(layers))
    for ax, col in zip(axes.flat, columns):
        for g in names:
            m = layers == g
            if col.kind == "numeric" or col.mechanism is not None:
                ax.plot(np.asarray(col.x, float)[m], e[m], "o", ms=4, label=g)
            else:
                levels = sorted(set(col.x))
                pos = np.array([levels.index(v) for v in col.x[m]], float)
                ax.plot(pos + 0.05 * names.index(g), e[m], "o", ms=4, label=g)
                ax.set_xticks(range(len(levels)), levels, rotation=30, fontsize=7)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(f"{col.name}" + ("" if col.testable else " (untestable)"), fontsize=9)
        ax.set_xlabel(col.feature, fontsize=8)
        ax.set_ylabel("residual (log, layer bias removed)", fontsize=8)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, title="layer")
    fig.subplots_adjust(hspace=0.55, wspace=0.35, left=0.08, right=0.98, top=0.95, bottom=0.08)
    return _png(fig)


def _measured_vs_predicted(rep):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = rep["rows"]
    meas = np.array([x["measured_kn"] for x in rows])
    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharex=True, sharey=True)
    panels = [("before: base model, with its layer bias", [x["predicted_with_bias_kn"] for x in rows])]
    if rows and rows[0]["extended_kn"] is not None:
        panels.append(("after: extended with " + rep["cause"]["mechanism"], [x["extended_kn"] for x in rows]))
    else:
        panels.append(("after: no extension (no cause)", [x["predicted_with_bias_kn"] for x in rows]))
    lo, hi = meas.min() * 0.8, meas.max() * 1.25
    for ax, (title, pred) in zip(axes, panels):
        ax.loglog(pred, meas, "o", ms=4)
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.6)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("predicted F-max (kN)")
        ax.set_ylabel("measured F-max (kN)")
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.13, top=0.92, wspace=0.25)
    return _png(fig)


def _per_layer(rep):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = rep["per_layer"]
    fig, ax = plt.subplots(figsize=(1.1 * len(rows) + 2.5, 3.2))
    for k, p in enumerate(rows):
        lo, hi = p["measured_ci95_kn"]
        if lo is not None and math.isfinite(lo):
            ax.errorbar([k - 0.1], [p["measured_mean_kn"]], yerr=[[p["measured_mean_kn"] - lo],
                                                                   [hi - p["measured_mean_kn"]]],
                        fmt="o", color="C0", label="measured mean, 95 % CI" if k == 0 else None)
        else:
            ax.plot([k - 0.1], [p["measured_mean_kn"]], "o", color="C0")
        ax.plot([k + 0.1], [p["predicted_kn"]], "s", color="C3", label="predicted (base model)" if k == 0 else None)
    ax.set_xticks(range(len(rows)), [p["layer"] for p in rows])
    ax.set_ylabel("F-max (kN)")
    ax.legend(fontsize=8)
    fig.subplots_adjust(left=0.15, right=0.97, bottom=0.12, top=0.95)
    return _png(fig)


def _effects(rep):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tested = [e for e in rep["screen"] if e["testable"] and "effect" in e]
    if not tested:
        return "<p>No column could be tested, so no effect size is shown.</p>"
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(tested) + 1.2))
    for k, e in enumerate(tested):
        se = e["se"]
        z = e["effect"] / se if se > 0 else 0.0
        half = (e["ci95"][1] - e["effect"]) / se if se > 0 else 0.0
        ax.errorbar([z], [k], xerr=[[half], [half]], fmt="o", color="C3" if e["p_adjusted"] < rep["alpha"] else "C0")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_yticks(range(len(tested)), [e["covariate"] for e in tested], fontsize=8)
    ax.set_xlabel("effect / its standard error, with the 95 % interval (red: significant after adjustment)",
                  fontsize=8)
    fig.subplots_adjust(left=0.3, right=0.97, bottom=0.25 if len(tested) < 4 else 0.12, top=0.95)
    return _png(fig)


def write_html(path, rep, columns, layers, r):
    from .runner import _atomic_write
    c = rep["cause"]
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>rockcut diagnose</title>"
             "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}</style></head><body>",
             "<h1>rockcut diagnose</h1>", f"<p><b>{html.escape(rep['verdict'])}</b></p>",
             f"<p>{rep['n_rows']} rows of {html.escape(rep['measured'])}; method {rep['method']}, fidelity "
             f"{rep['fidelity']}, alpha {rep['alpha']}; runs: {rep['runs']['baseline']} baseline, "
             f"{rep['runs']['extension']} extension, {rep['runs']['cached']} cached; {rep['wall_s']:.0f} s.</p>",
             "<h2>What the base model gets wrong, layer by layer</h2><table><tr><th>layer</th><th>n</th>"
             "<th>measured mean (kN)</th><th>95 % CI</th><th>predicted (kN)</th><th>measured / predicted</th>"
             "<th>outside the CI?</th></tr>"]
    for p in rep["per_layer"]:
        parts.append(f"<tr><td>{p['layer']}</td><td>{p['n']}</td><td>{_fmt(p['measured_mean_kn'])}</td>"
                     f"<td>{_fmt(p['measured_ci95_kn'])}</td><td>{_fmt(p['predicted_kn'])}</td>"
                     f"<td>{_fmt(p['ratio'])}</td><td>{'yes' if p['outside_ci'] else 'no'}</td></tr>")
    t = rep["misfit_test"]
    parts.append(f"</table><p>{html.escape(t['question'])} F = {_fmt(t['F'])}, p = {_fmt(t['p'])}.</p>")
    parts.append(_per_layer(rep))
    parts.append("<h2>The screen</h2><table><tr><th>column</th><th>kind</th><th>feature</th><th>mechanism</th>"
                 "<th>effect</th><th>95 % CI</th><th>p</th><th>p adjusted</th><th>notes</th></tr>")
    for e in rep["screen"]:
        notes = e.get("reason", "")
        if e.get("confounded_with"):
            notes += " confounded with " + ", ".join(e["confounded_with"])
        if e.get("p_conditional") is not None:
            notes += f" given {e['given']}: p adjusted {_fmt(e.get('p_conditional_adjusted'))}"
        parts.append(f"<tr><td>{html.escape(e['covariate'])}</td><td>{e['kind']}</td><td>{html.escape(e['feature'])}"
                     f"</td><td>{e['mechanism'] or '-'}</td><td>{_fmt(e.get('effect'))}</td><td>{_fmt(e.get('ci95'))}"
                     f"</td><td>{_fmt(e.get('p'))}</td><td>{_fmt(e.get('p_adjusted'))}</td>"
                     f"<td>{html.escape(notes)}</td></tr>")
    parts.append("</table>")
    if c is not None and rep.get("extension"):
        x = rep["extension"]
        parts.append(f"<h2>The extension</h2><p>{x['mechanism']} switched on: {html.escape(str(x['theta_name']))} "
                     f"= {_fmt(x['theta'])} {html.escape(str(x['theta_unit'] or ''))} (95 % CI {_fmt(x['theta_ci95'])}); "
                     f"scale {_fmt((x['scale'] or {}).get('lambda'))} (1 = the mechanism's own magnitude); emulator "
                     f"error {_fmt(x['emulator_check_error'])} (check runs), {_fmt(x['emulator_loo_error'])} "
                     "(leave-one-out over the grid), in log units.</p>")
    parts.append(f"<h2>Out of sample</h2><p>RMS log error, baseline {_fmt(rep['baseline_error'])}, extended "
                 f"{_fmt(rep['extended_error'])}: gain {_fmt(rep['gain'])}, p {_fmt(rep['gain_p'])} "
                 f"({rep['cross_validation']['folds']} folds, selection redone in each).</p>")
    d = rep["detectable_effect"]
    parts.append("<h2>The smallest effect the data could reveal (80 % power)</h2>")
    if d["by_column"]:
        parts.append("<table><tr><th>column</th><th>feature</th><th>slope</th><th>% per unit</th>"
                     "<th>% over the observed range</th><th>by simulating the screen: slope</th>"
                     "<th>% over the range</th></tr>")
        for k, v in d["by_column"].items():
            parts.append(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v['feature'])}</td><td>{_fmt(v['slope'])}</td>"
                         f"<td>{_fmt(v['pct_per_unit'], '.1f')}</td><td>{_fmt(v['pct_over_range'], '.1f')}</td>"
                         f"<td>{_fmt(v.get('slope_simulated'))}</td>"
                         f"<td>{_fmt(v.get('pct_over_range_simulated'), '.1f')}</td></tr>")
        parts.append(f"<p>{html.escape(d['note'])}</p>")
        parts.append("</table>")
    else:
        parts.append(f"<p>{html.escape(d['note'])}</p>")
    parts.append("<h2>Residual against each candidate column</h2>" + _residual_plots(columns, layers, r))
    parts.append("<h2>Measured against predicted</h2>" + _measured_vs_predicted(rep))
    parts.append("<h2>Effect sizes</h2>" + _effects(rep))
    parts.append("</body></html>")

    def write(fh):
        fh.write("\n".join(parts))
    _atomic_write(path, write, "--out")
