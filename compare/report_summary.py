"""The report's opening: the study-level table (one row per layer) and one paragraph of what it found,
both generated from the layers' numbers."""
from __future__ import annotations

import math

from .report_causes import SOLVER


def _ok(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def study_rows(report):
    rows = []
    for name, ld in report["layers"].items():
        row = {"layer": name, "ucs_mpa": ld["lab"]["ucs_mpa"], "lab_fmax_kn": ld["measured"]["mean"],
               "lab_fmax_ci95_kn": ld["measured"]["ci95"], "published_class": ld["published"]["class"],
               "published_se_kwh_m3": ld["published"]["se_kwh_m3"], "published_icr_m3_h": ld["published"]["icr_m3_h"],
               "field_icr_m3_h": (ld.get("field") or {}).get("cutting_rate_m3_h"), "methods": {}}
        for m, g in ld["methods"].items():
            ind, lc = g.get("indentation") or {}, g.get("linear_cut") or {}
            unc = g.get("linear_cut_unc") or {}
            row["methods"][m] = {
                "virtual_ucs_mpa": (g.get("calibration") or {}).get("ucs_mpa"),
                "fmax_kn": ind.get("fmax_kn"), "chipped": ind.get("chipped"),
                "class": g["class"]["class"], "class_strict": g["class"]["class_strict"],
                "se_kwh_m3": lc.get("se_kwh_m3"), "se_ci95_half": unc.get("se_kwh_m3"),
                "icr_m3_h": lc.get("icr_m3_h"), "icr_ci95_half": unc.get("icr_m3_h"),
                "failed": len(g["failed"])}
        rows.append(row)
    return rows


def summary_paragraph(report):
    """One paragraph: what the report found, in numbers (no fixed verdicts)."""
    rows = report["table"]
    n = len(rows)
    parts = [f"{n} layer{'s' if n != 1 else ''} of {report['study']} at {report['fidelity']} fidelity, "
             f"{', '.join(SOLVER[m] for m in report['methods'])}, seed{'s' if len(report['seeds']) > 1 else ''} "
             f"{', '.join(map(str, report['seeds']))}."]
    if report.get("model_overrides"):
        parts.append("Model switches given with --model (over setups.toml): "
                     + ", ".join(f"{k} = {v}" for k, v in report["model_overrides"].items()) + ".")
    for m in report["methods"]:
        inside, tried, match, classed = 0, 0, 0, 0
        for r in rows:
            v = r["methods"].get(m, {})
            lo, hi = r["lab_fmax_ci95_kn"]
            if _ok(v.get("fmax_kn")) and _ok(lo):
                tried += 1
                inside += lo <= v["fmax_kn"] <= hi
            if v.get("class") and r["published_class"]:
                classed += 1
                match += v["class"] == r["published_class"]
        text = []
        if tried:
            text.append(f"{SOLVER[m]}'s indentation F-max falls inside the lab's 95 % CI in {inside} of {tried} "
                        f"layer{'s' if tried != 1 else ''}")
        if classed:
            text.append(f"{'its' if tried else SOLVER[m] + chr(39) + 's'} class by Table 6's rule matches the "
                        f"published one in {match} of {classed}")
        if text:
            parts.append("; ".join(text) + ".")
    for r in rows:
        for m, v in r["methods"].items():
            if _ok(v.get("se_kwh_m3")) and _ok(r.get("published_se_kwh_m3")):
                icr = f", ICR {v['icr_m3_h']:.1f} m3/h" if _ok(v.get("icr_m3_h")) else ""
                field = f" (field {r['field_icr_m3_h']:g} m3/h)" if _ok(r.get("field_icr_m3_h")) else ""
                parts.append(f"Layer {r['layer']}, {SOLVER[m]}: SE {v['se_kwh_m3']:.1f} kWh/m3 against the paper's "
                             f"{r['published_se_kwh_m3']:g}{icr}{field}.")
    win = (report.get("chipping_windows") or {}).get("windows") or []
    if win and len(win[0]["layers"]) > 1:
        k = len(win[0]["layers"])
        said = " or ".join(f"{w['n_low']:.2f}-{w['n_high']:.2f} ({', '.join(w['layers'])})" for w in win)
        parts.append(f"Over the study's measured layers, a model whose indentation F-max is one number N times BTS d^2 "
                     f"(d the {report['chipping_windows']['edge_distance_mm']:g} mm edge distance; a chip broken out "
                     f"in tension) can put at most {k} layer{'s' if k != 1 else ''} inside the lab's 95 % CIs, with N in "
                     f"{said}; each method's N is in the reconciliation tables.")
    explained = unexplained = 0
    for ld in report["layers"].values():
        for row in ld["reconciliation"]:
            if row["quantity"] == "chipping_number":
                continue     # the F-max row over a constant: its difference is the F-max row's, counted there
            for m, c in row["causes"].items():
                if c and c[0].startswith("no cause found"):
                    unexplained += 1
                else:
                    explained += 1
    big = []
    for name, ld in report["layers"].items():
        for row in ld["reconciliation"]:
            if row["section"] in ("calibration", "field") or row["quantity"] in ("fside_mean_kn", "icr_m3_h", "chipping_number"):
                continue     # calibration is its own table; a near-zero side force has no ratio; ICR follows SE
            for m, v in row["methods"].items():
                if v.get("beyond_scatter") and _ok(v.get("rel")) and v["rel"] > -1.0:
                    big.append((abs(math.log1p(v["rel"])), name, m, row, v))     # by factor, above or below
    if big:
        big.sort(key=lambda t: -t[0])
        said = []
        for _, name, m, row, v in big[:3]:
            cause = (row["causes"].get(m) or [""])[0]
            said.append(f"{SOLVER[m]}'s {row['label']} on {name} is {v['rel']:+.0%} from {row['reference_source']}"
                        + (f" ({cause})" if cause and not cause.startswith("no cause") else " (no cause found)"))
        parts.append("Largest differences: " + "; ".join(said) + ".")
    parts.append(f"{explained + unexplained} difference{'s' if explained + unexplained != 1 else ''} exceed their "
                 f"scatter; {explained} carry a cause the numbers support, {unexplained} are stated without one.")
    if report["failed"]:
        parts.append(f"{len(report['failed'])} run{'s' if len(report['failed']) != 1 else ''} failed "
                     f"({'; '.join(f['run'] for f in report['failed'][:4])}{'; ...' if len(report['failed']) > 4 else ''}): "
                     "their numbers are missing below.")
    if report["fidelity"] == "smoke":
        parts.append("Smoke fidelity proves the pipeline only: its resolution does not resolve the tip or the depth of cut.")
    return " ".join(parts)
