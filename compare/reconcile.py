"""Both methods, the same tests, one table: where each simulation agrees with the lab, and by how much not.

For a layer: each method's calibration (UCS, BTS, E against Table 3), its indentation F-max against the
measured specimens (mean and 95 % CI of Table 4), its linear cut against the paper's simulated cut (where the
study has one) and the field rate, the class the simulated numbers give, and the two methods against each other.
Disagreements are reported with their size; nothing is adjusted to make them go away.
"""
from __future__ import annotations

import math
from pathlib import Path

from .classify import classify
from .provenance import provenance, utc_now
from .runner import write_json, run_test
from .stats import describe

LINEAR_CUT_METRICS = ("fmax_kn", "fmean_kn", "fnormal_mean_kn", "fside_mean_kn", "volume_cm3", "se_kwh_m3", "icr_m3_h")


def _rel(sim, ref):
    if sim is None or ref in (None, 0) or not math.isfinite(sim):
        return None
    return sim / ref - 1.0


def reconcile_layer(study, layer, methods=("dem", "fem"), tests=("indentation", "linear_cut"), fidelity="smoke",
                    out_dir="out", seed=0, log=print, overwrite=False):
    started = utc_now()
    lay = study.layer(layer)
    out_dir = Path(out_dir)
    measured = describe([s.fmax_kn for s in study.specimens_of(layer)])
    ref = lay.paper_simulation
    report = {"layer": layer, "fidelity": fidelity, "seed": seed,
              "measured": {"ucs_mpa": lay.ucs_mpa, "bts_mpa": lay.bts_mpa, "e_gpa": lay.e_gpa,
                           "fmax_kn": measured.mean, "fmax_ci95_kn": list(measured.ci95), "fmax_cv": measured.cv},
              "paper_simulation": ref, "field_rate": lay.field_rate, "methods": {}}
    report["interrupted"] = False
    for method in methods:
        entry = {}
        for test in tests:
            summary = run_test(study, layer, method, test, fidelity, out_dir / method / test, seed=seed, log=log,
                               overwrite=overwrite)
            entry[test] = summary
            if summary["interrupted"]:
                report["interrupted"] = True
                report["partial"] = f"{method} {test} was interrupted; the runs after it were not made"
                break
        if report["interrupted"]:
            report["methods"][method] = entry
            break
        cal = next(iter(entry.values()))["calibration"] if entry else {}
        entry["calibration_error"] = {k: _rel(cal.get(k), cal.get("targets", {}).get(k)) for k in ("ucs_mpa", "bts_mpa", "e_gpa")}
        if "indentation" in entry:
            f = entry["indentation"]["fmax_kn"]
            entry["indentation_vs_lab"] = {"sim_kn": f, "lab_mean_kn": measured.mean, "rel": _rel(f, measured.mean),
                                           "inside_ci95": measured.ci95[0] <= f <= measured.ci95[1]}
        if "linear_cut" in entry and ref:
            lc = entry["linear_cut"]
            scale = ref["travel_mm"] / lc["travel_mm"] if lc["travel_mm"] else math.nan
            comp = {}
            for k in LINEAR_CUT_METRICS:
                sim = lc.get(k)
                if k == "volume_cm3" and sim is not None:
                    sim = sim * scale          # a shorter run is compared per unit travel
                comp[k] = {"sim": sim, "paper": ref.get(k), "rel": _rel(sim, ref.get(k))}
            entry["linear_cut_vs_paper"] = comp
            if lay.field_rate:
                comp["icr_vs_field"] = {"sim": lc["icr_m3_h"], "field": lay.field_rate["cutting_rate_m3_h"],
                                        "rel": _rel(lc["icr_m3_h"], lay.field_rate["cutting_rate_m3_h"])}
        if "linear_cut" in entry:
            entry["linear_cut_vs_empirical"] = _empirical_beside(study, lay, entry["linear_cut"])
        # Table 6 classifies by the indentation's F-max (with UCS); the linear cut's F-bar-max at 2 mm is another
        # test's force and would read "easy" for every layer. SE comes from the linear cut where it was run.
        fmax = entry.get("indentation", {}).get("fmax_kn")
        se = entry.get("linear_cut", {}).get("se_kwh_m3")
        entry["class"] = classify(lay.ucs_mpa, fmax, se if se is not None and math.isfinite(se) else None)
        entry["class"]["fmax_from"] = "indentation" if fmax is not None else "none (no indentation run)"
        report["methods"][method] = entry
    if len(methods) == 2 and not report["interrupted"]:
        a, b = (report["methods"][m] for m in methods)
        report["between_methods"] = {
            test: {k: _rel(a[test].get(k), b[test].get(k)) for k in ("fmax_kn", "fmean_kn", "volume_cm3", "se_kwh_m3")}
            for test in tests if test in a and test in b}
    out_dir.mkdir(parents=True, exist_ok=True)
    report["provenance"] = provenance(None, None, started)
    write_json(out_dir / "reconcile.json", report)
    if report["interrupted"]:
        log(f"rockcut compare: stopped: {report['partial']} ({out_dir}/reconcile.json is marked partial)")
    else:
        log(format_reconciliation(report))
    return report


def _empirical_beside(study, lay, lc):
    """The linear cut's F-bar-max beside the empirical peak-force estimates at the same depth of cut."""
    from . import units
    from .empirical import all_estimates
    pick = study.setups["pick"]
    depth_mm = study.setups["linear_cut"]["depth_of_cut_mm"]
    est = all_estimates(lay.bts_mpa * units.MPA, lay.ucs_mpa * units.MPA, depth_mm * units.MM, pick["tip_angle_deg"],
                        pick["friction"])
    return {"depth_mm": depth_mm, "sim_fmax_kn": lc["fmax_kn"],
            "estimates_kn": {k: v / units.KN for k, v in est.items()},
            "rel": {k: _rel(lc["fmax_kn"], v / units.KN) for k, v in est.items()},
            "label": "empirical peak-force formulas (orientation only: factor-of-two errors are usual)"}


def _pct(x):
    return "-" if x is None or not math.isfinite(x) else f"{x:+.0%}"


def format_reconciliation(report):
    m = report["measured"]
    lines = [f"Layer {report['layer']} at {report['fidelity']} fidelity (seed {report['seed']})",
             f"  lab: UCS {m['ucs_mpa']:.2f} MPa, BTS {m['bts_mpa']:.2f} MPa, E {m['e_gpa']:.2f} GPa, "
             f"indentation F-max {m['fmax_kn']:.2f} kN (95 % CI {m['fmax_ci95_kn'][0]:.2f}-{m['fmax_ci95_kn'][1]:.2f}, "
             f"CV {m['fmax_cv']:.0%})"]
    for method, e in report["methods"].items():
        ce = e["calibration_error"]
        lines.append(f"  {method}: calibration UCS {_pct(ce['ucs_mpa'])}, BTS {_pct(ce['bts_mpa'])}, E {_pct(ce['e_gpa'])}")
        if "indentation_vs_lab" in e:
            iv = e["indentation_vs_lab"]
            where = "inside" if iv["inside_ci95"] else "OUTSIDE"
            lines.append(f"    indentation F-max {iv['sim_kn']:.2f} kN vs lab {iv['lab_mean_kn']:.2f} kN: {_pct(iv['rel'])} "
                         f"({where} the lab's 95 % CI)")
        if "linear_cut" in e:
            lc = e["linear_cut"]
            lines.append(f"    linear cut: F-bar-max {lc['fmax_kn']:.2f} kN, mean Fc {lc['fmean_kn']:.2f} / Fn "
                         f"{lc['fnormal_mean_kn']:.2f} / Fs {lc['fside_mean_kn']:.2f} kN, V {lc['volume_cm3']:.3f} cm3 over "
                         f"{lc['travel_mm']:.0f} mm, SE {lc['se_kwh_m3']:.1f} kWh/m3, ICR {lc['icr_m3_h']:.1f} m3/h")
            if "linear_cut_vs_paper" in e:
                comp = e["linear_cut_vs_paper"]
                lines.append("    vs the paper's PFC3D cut: " + ", ".join(
                    f"{k.replace('_kn', '').replace('_cm3', '').replace('_kwh_m3', '').replace('_m3_h', '')} {_pct(v['rel'])}"
                    for k, v in comp.items() if k != "icr_vs_field"))
                if "icr_vs_field" in comp:
                    lines.append(f"    ICR vs the field's {comp['icr_vs_field']['field']:g} m3/h: {_pct(comp['icr_vs_field']['rel'])}")
            emp = e.get("linear_cut_vs_empirical")
            if emp:
                lines.append(f"    F-bar-max vs the {emp['label']} at {emp['depth_mm']:g} mm: " + ", ".join(
                    f"{k} {v:.2f} kN ({_pct(emp['rel'][k])})" for k, v in emp["estimates_kn"].items()))
        c = e["class"]
        lines.append(f"    class from the simulated numbers (Table 6 rule, UCS and the indentation F-max): {c['class']} "
                     f"(strict, with SE: {c['class_strict']})")
    if "between_methods" in report:
        for test, d in report["between_methods"].items():
            a, b = report["methods"]
            lines.append(f"  {a} vs {b}, {test}: " + ", ".join(f"{k} {_pct(v)}" for k, v in d.items()))
    return "\n".join(lines)
