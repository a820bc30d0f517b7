"""The study report: per layer, the lab's numbers, the measured F-bar-max with its scatter, the
empirical estimates and the class by both rules; and a check of the paper's own arithmetic."""
from __future__ import annotations

import math

from . import units
from .classify import classify
from .empirical import all_estimates
from .lab import strength_consistency
from .stats import describe


def layer_report(study, name):
    layer = study.layer(name)
    fmax = describe([s.fmax_kn for s in study.specimens_of(name)])
    pick = study.setups["pick"]
    depths = {"linear_cut": study.setups["linear_cut"]["depth_of_cut_mm"],
              "indentation_edge": study.setups["indentation"]["edge_distance_mm"]}
    estimates = {}
    for label, depth_mm in depths.items():
        est = all_estimates(layer.bts_mpa * units.MPA, layer.ucs_mpa * units.MPA, depth_mm * units.MM,
                            pick["tip_angle_deg"], pick["friction"])
        estimates[label] = {"depth_mm": depth_mm, **{k: v / units.KN for k, v in est.items()}}
    se = layer.properties.get("published_se_kwh_m3")
    cls = classify(layer.ucs_mpa, fmax.mean, se)
    implied, rel = strength_consistency(layer.ucs_mpa, layer.cohesion_mpa, layer.friction_angle_deg)
    return {
        "layer": name,
        "ucs_mpa": layer.ucs_mpa,
        "bts_mpa": layer.bts_mpa,
        "ucs_bts_ratio": layer.ucs_bts_ratio,
        "e_gpa": layer.e_gpa,
        "cohesion_mpa": layer.cohesion_mpa,
        "friction_angle_deg": layer.friction_angle_deg,
        "mc_ucs_mpa": implied,
        "mc_ucs_rel_diff": rel,
        "fmax_kn": fmax.mean,
        "fmax_std_kn": fmax.std,
        "fmax_cv": fmax.cv,
        "fmax_ci95_kn": list(fmax.ci95),
        "n_specimens": fmax.n,
        "se_kwh_m3": se,
        "empirical_fmax_kn": estimates,
        "class": cls["class"],
        "class_strict": cls["class_strict"],
        "class_levels": cls["levels"],
        "classes_disagree": cls["disagree"],
        "class_note": cls.get("reason"),
        "published_class": layer.properties.get("published_class"),
        "published_fmax_kn": layer.properties.get("published_fmax_kn"),
    }


def study_report(study):
    return [layer_report(study, name) for name in study.layers]


def paper_arithmetic(study):
    """Recompute the paper's SE and ICR for layer b from its own rounded inputs, and the field rate.

    Returns a list of dicts: quantity, paper value, recomputed value, note.
    """
    out = []
    for layer in study.layers.values():
        sim = layer.paper_simulation
        if sim:
            se = units.specific_energy_kwh_m3(sim["fmean_kn"] * units.KN, sim["travel_mm"] * units.MM,
                                              sim["volume_cm3"] * units.CM3)
            icr = units.icr_m3_h(se, sim["energy_transfer_ratio"], sim["cutting_power_kw"])
            out.append({"layer": layer.name, "quantity": "se_kwh_m3", "paper": sim["se_kwh_m3"], "recomputed": se,
                        "note": (f"Eq. 5 with the paper's {sim['fmean_kn']:.2f} kN, {sim['travel_mm']:g} mm, "
                                 f"{sim['volume_cm3']:.2f} cm3 gives {se:.2f} kWh/m3; the paper rounded it to "
                                 f"{sim['se_kwh_m3']:g}")})
            out.append({"layer": layer.name, "quantity": "icr_m3_h", "paper": sim["icr_m3_h"], "recomputed": icr,
                        "note": (f"Eq. 6 with SE {se:.2f} gives {icr:.1f} m3/h; the paper reported "
                                 f"{sim['icr_m3_h']:g} from the rounded SE {sim['se_kwh_m3']:g}")})
        fr = layer.field_rate
        if fr:
            rate = (fr["daily_advance_m"] * fr["roadway_width_m"] * fr["roadway_height_m"]
                    / fr["cutting_hours_per_day"])
            out.append({"layer": layer.name, "quantity": "field_rate_m3_h", "paper": fr["cutting_rate_m3_h"],
                        "recomputed": rate,
                        "note": (f"{fr['daily_advance_m']:g} m/day x {fr['roadway_width_m']:g} x "
                                 f"{fr['roadway_height_m']:g} m profile / {fr['cutting_hours_per_day']:g} h "
                                 f"= {rate:.1f} m3/h (paper {fr['cutting_rate_m3_h']:g})")})
    return out


def _num(x, fmt):
    return "-" if x is None or not math.isfinite(x) else format(x, fmt)


def format_table(rows, arithmetic):
    head = (f"{'layer':<6}{'UCS':>8}{'BTS':>7}{'UCS/BTS':>8}{'Fmax':>7}{'95% CI':>14}{'CV':>6}"
            f"{'Evans':>7}{'Goktan':>7}{'R&L':>7}{'Evans':>7}{'Goktan':>7}{'R&L':>7}  {'class':<10}{'strict':<10}{'paper':<10}{'MC UCS':>8}")
    units_line = (f"{'':<6}{'MPa':>8}{'MPa':>7}{'':>8}{'kN':>7}{'kN':>14}{'':>6}"
                  f"{'@2mm':>7}{'kN':>7}{'kN':>7}{'@9mm':>7}{'kN':>7}{'kN':>7}  {'':<10}{'':<10}{'':<10}{'diff':>8}")
    lines = [head, units_line]
    for r in rows:
        e = r["empirical_fmax_kn"]["linear_cut"]
        e9 = r["empirical_fmax_kn"]["indentation_edge"]
        ci = {0: "no specimens", 1: "n=1, no CI"}.get(r["n_specimens"], f"{r['fmax_ci95_kn'][0]:.2f}-{r['fmax_ci95_kn'][1]:.2f}")
        flag = " *" if r["classes_disagree"] else ""
        lines.append(f"{r['layer']:<6}{r['ucs_mpa']:>8.2f}{r['bts_mpa']:>7.2f}{r['ucs_bts_ratio']:>8.1f}"
                     f"{_num(r['fmax_kn'], '.2f'):>7}{ci:>14}{_num(r['fmax_cv'], '.0%'):>6}"
                     f"{e['evans_1984']:>7.2f}{e['goktan_1997']:>7.2f}{e['roxborough_liu_1995']:>7.2f}"
                     f"{e9['evans_1984']:>7.2f}{e9['goktan_1997']:>7.2f}{e9['roxborough_liu_1995']:>7.2f}  "
                     f"{r['class']:<10}{(r['class_strict'] + flag):<10}{(r['published_class'] or '-'):<10}"
                     f"{r['mc_ucs_rel_diff']:>+8.1%}")
    depth = rows[0]["empirical_fmax_kn"]["linear_cut"]["depth_mm"] if rows else math.nan
    edge = rows[0]["empirical_fmax_kn"]["indentation_edge"]["depth_mm"] if rows else math.nan
    lines.append("")
    lines.append("Fmax: measured F-bar-max of the indentation specimens (mean, Student-t 95 % CI, CV).")
    lines.append(f"Evans / Goktan / R&L: empirical peak-force estimates (Evans 1984, Goktan 1997, Roxborough & Liu 1995) "
                 f"at d = {depth:g} mm (the linear cut's depth) and d = {edge:g} mm (the indentation's edge distance); "
                 f"orientation only, factor-of-two errors are usual.")
    lines.append("class: Table 6 rule (worst of UCS and F-bar-max levels); strict: worst of every available "
                 "criterion incl. SE; paper: Table 6.")
    lines.append("MC UCS diff: UCS implied by the layer's (c, phi), 2c cos(phi)/(1 - sin(phi)), against the measured UCS.")
    for r in rows:
        if r["classes_disagree"]:
            lines.append(f"* {r['layer']}: {r['class_note']}")
    if arithmetic:
        lines.append("")
        lines.append("The paper's arithmetic, recomputed:")
        for a in arithmetic:
            lines.append(f"  {a['layer']}: {a['note']}")
    return "\n".join(lines)


def format_reduction(report):
    """lab_tests.csv reduced by Eq. 1-4, beside the values layers.toml gives."""
    lines = ["", "lab_tests.csv reduced by Eq. 1-4 (beside layers.toml):"]
    for layer, entry in report.items():
        parts = []
        for key, label in (("ucs_mpa", "UCS"), ("bts_mpa", "BTS"), ("cohesion_mpa", "c"),
                           ("friction_angle_deg", "phi")):
            e = entry[key]
            if e["reduced"] is None:
                continue
            rel = "" if e["rel"] is None else f" ({e['rel']:+.1%})"
            parts.append(f"{label} {e['reduced']:.2f} vs {e['layers_toml']:g}{rel}")
        n = entry["counts"]
        lines.append(f"  {layer}: " + ("; ".join(parts) if parts else "no lab tests") +
                     f"  [n = {n['n_ucs']} UCS, {n['n_bts']} BTS, {n['n_triaxial']} triaxial]")
    return "\n".join(lines)
