"""The reconciliation table: every quantity per method, beside the lab or the reference study and beside the
other method; each difference larger than the scatter carries the causes that the numbers support.

A cause is a sentence built from the run's and the study's numbers, and only when the numbers that support
it hold (e.g. "femcut erodes crushed elements, so its volume is only the groove's" only when femcut
separated no chip and its volume is within a factor two of the groove the cone ploughs). Where no rule
fits, the row says so: the difference is stated, not explained.

Scatter: the lab's F-max, the Student-t 95 % CI of the specimens' mean; the paper's F-bar-max, the range of
its cycle peaks; a calibrated property, the calibration's tolerance; any other reference value (the paper
gives no scatter), the run's own 95 % uncertainty or, without one, `POINT_TOLERANCE`.
"""
from __future__ import annotations

import math

from .chipping import chipping_number

POINT_TOLERANCE = 0.10
SOLVER = {"dem": "demcut", "fem": "femcut"}
LINEAR_CUT = (("fmax_kn", "F-bar-max", "kN"), ("fmean_kn", "mean cutting force Fc", "kN"),
              ("fnormal_mean_kn", "mean normal force Fn", "kN"), ("fside_mean_kn", "mean side force Fs", "kN"),
              ("volume_cm3", "cut volume (per the reference's travel)", "cm3"),
              ("se_kwh_m3", "specific energy SE (Eq. 5)", "kWh/m3"), ("icr_m3_h", "instantaneous cutting rate ICR (Eq. 6)", "m3/h"))


def _ok(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def _rel(a, b):
    return a / b - 1.0 if _ok(a) and _ok(b) and b != 0 else None


def _pct(x):
    return f"{x:+.0%}" if _ok(x) else "-"


def groove_volume_cm3(depth_mm, tip_angle_deg, travel_mm):
    """The volume a cone ploughs as a V-groove of the depth of cut (no chips): d^2 tan(half angle) x travel."""
    return depth_mm ** 2 * math.tan(math.radians(tip_angle_deg / 2.0)) * travel_mm / 1000.0


def _beyond_interval(value, unc, lo, hi):
    if not (_ok(value) and _ok(lo) and _ok(hi)):
        return None
    u = unc if _ok(unc) else 0.0
    return value + u < lo or value - u > hi


def _beyond_point(value, unc, ref, tol=POINT_TOLERANCE):
    if not (_ok(value) and _ok(ref)) or ref == 0:
        return None
    allowed = max(tol * abs(ref), unc if _ok(unc) else 0.0)
    return abs(value - ref) > allowed


def _between(a, ua, b, ub):
    if not (_ok(a) and _ok(b)):
        return None, None
    rel = _rel(a, b)
    if _ok(ua) and _ok(ub):
        return rel, abs(a - b) > math.hypot(ua, ub)
    return rel, abs(a - b) > POINT_TOLERANCE * max(abs(a), abs(b))


# ------------------------------------------------------------------------------------------------ causes
def _resolution_causes(m, ld, test):
    res, tip, depth = ld["resolution_mm"], ld["tip_radius_mm"], ld["depth_of_cut_mm"]
    out = []
    if res > 2.0 * tip:
        out.append(f"at {ld['fidelity']} fidelity the {res:g} mm {'grains' if m == 'dem' else 'elements'} are "
                   f"{res / tip:.0f}x the {tip:g} mm tip radius, so the tip and the stress under it are not resolved")
    if test == "linear_cut" and res > depth / 2.0:      # fewer than two grains / elements across the cut's depth
        out.append(f"the {depth:g} mm depth of cut is {depth / res:.1f} {'grain' if m == 'dem' else 'element'}"
                   f"{'s' if depth / res != 1 else ''} deep at {res:g} mm resolution")
    return out


def _calibration_causes(m, ld, key):
    cal = ld["methods"][m].get("calibration") or {}
    out = []
    rel = _rel(cal.get(key), (cal.get("targets") or {}).get(key))
    if _ok(rel) and abs(rel) > ld["tolerance"]:
        ratio = cal.get("ucs_bts_ratio") or {}
        if key in ("ucs_mpa", "bts_mpa") and _ok(ratio.get("achieved")) and _ok(ratio.get("target")) and \
                abs(ratio["achieved"] / ratio["target"] - 1) > ld["tolerance"]:
            out.append(f"{SOLVER[m]} reached UCS/BTS = {ratio['achieved']:.1f} where the layer has "
                       f"{ratio['target']:.1f}, so UCS and BTS cannot both be met")
        if cal.get("notes"):
            out.append(f"the calibration says: {cal['notes'].strip().rstrip('.')}")
        if not out:
            out.append(f"the {SOLVER[m]} fit stopped {rel:+.0%} from the target")
    return out


def _input_calibration_causes(m, ld):
    """A run's numbers follow its material: name the calibrated properties that missed Table 3."""
    cal = ld["methods"][m].get("calibration") or {}
    t = cal.get("targets") or {}
    misses = [f"{k.split('_')[0].upper()} {_pct(_rel(cal.get(k), t.get(k)))}" for k in ("ucs_mpa", "bts_mpa", "e_gpa")
              if _ok(_rel(cal.get(k), t.get(k))) and abs(_rel(cal.get(k), t.get(k))) > ld["tolerance"]]
    return [f"its material missed Table 3 ({', '.join(misses)})"] if misses else []


def _indentation_causes(m, ld, value, ref):
    r = ld["methods"][m].get("indentation") or {}
    out = []
    if r.get("chipped") is False:
        out.append(f"no chip separated within the test's {ld['indentation_depth_mm']:g} mm, so F-max "
                   f"{value:.2f} kN is the curve's maximum, not a chipping force")
    out += _input_calibration_causes(m, ld)
    out += _chipping_causes(m, ld, value)
    out += _resolution_causes(m, ld, "indentation")
    if _ok(value) and _ok(ref) and value > ref and not _input_calibration_causes(m, ld) and ld.get("joint_spacing_mm"):
        out.append(f"{SOLVER[m]}'s rock is homogeneous and unjointed, while the layer's densest joint set is "
                   f"{ld['joint_spacing_mm']:g} mm apart ('{ld['joint_level']}'), within reach of a chip from "
                   f"the {ld['edge_distance_mm']:g} mm edge; the lab's chips may follow joints")
    return out


def _chipping_causes(m, ld, value):
    """Compare this layer's lab chipping number with the study's other layers and with the model's own (its F-max
    over the BTS it was calibrated to). Said only when this layer's lab number lies outside the other layers'."""
    lab = ld.get("lab_chipping_numbers") or {}
    here = lab.get(ld.get("layer"))
    others = [v for k, v in lab.items() if k != ld.get("layer") and _ok(v)]
    bts = (ld["methods"][m].get("calibration") or {}).get("bts_mpa")
    own = chipping_number(value, bts, ld["edge_distance_mm"])
    if not (_ok(here) and _ok(own)) or len(others) < 2:
        return []
    lo, hi = min(others), max(others)
    d = f"BTS d^2 (d the {ld['edge_distance_mm']:g} mm edge distance)"
    if lo <= here <= hi:
        if own < lo or own > hi:
            return [f"{SOLVER[m]}'s F-max is {own:.1f} x its own {d}, outside the {lo:.1f}-{hi:.1f} of the lab's "
                    f"layers (this one {here:.1f}): its chip needs {'more' if own > hi else 'less'} force per unit "
                    f"tensile strength than any layer's specimens"]
        return []
    side = "less" if here < lo else "more"
    fits = lo <= own <= hi
    return [f"this layer's specimens chipped at {here:.1f} x {d}, {side} than the study's other layers "
            f"({lo:.1f}-{hi:.1f}); {SOLVER[m]}'s F-max is {own:.1f} x its own BTS d^2"
            + (", inside the other layers' range: the model chips as the other layers' rock does, and this layer's "
               "specimens broke at a force their tensile strength does not explain (a toughness that does not "
               "follow BTS, a flaw or a bedding plane, or a BTS that does not represent them)" if fits else "")]


def _volume_causes(m, ld, value, ref, lc):
    out = []
    g = groove_volume_cm3(ld["depth_of_cut_mm"], ld["tip_angle_deg"], ld["reference_travel_mm"])
    chips = ld["methods"][m].get("linear_cut_chips_cm3")
    res, depth = ld["resolution_mm"], ld["depth_of_cut_mm"]
    body = "grains" if m == "dem" else "elements"
    if _ok(value) and g > 0:
        k = value / g
        if m == "fem" and _ok(chips) and chips <= 0.05 * value and 0.5 <= k <= 2.0:
            out.append(f"femcut erodes crushed elements, so its volume is only the groove's: {value:.3f} cm3 against "
                       f"{g:.3f} cm3 for a {depth:g} mm deep {ld['tip_angle_deg']:g} deg groove over "
                       f"{ld['reference_travel_mm']:g} mm, with {chips:.3f} cm3 in chips")
        elif k > 2.0 and _ok(chips) and chips > 0.05 * value:
            out.append(f"{SOLVER[m]} removed {k:.1f}x the groove's {g:.3f} cm3, {chips:.3f} cm3 of it in chips that "
                       f"broke out beside and ahead of the pick")
        elif k > 2.0 and res > depth / 2.0:
            out.append(f"{SOLVER[m]} removed {k:.1f}x the groove's {g:.3f} cm3: its {res:g} mm {body} come away "
                       f"whole, so a cut {depth / res:.1f} {body} deep removes more than the groove")
        elif k > 2.0:
            out.append(f"{SOLVER[m]} removed {k:.1f}x the groove's {g:.3f} cm3: more than the cone ploughs, so rock "
                       f"broke away beside the groove" + ("" if _ok(chips) else " (the run reports no chip volume)"))
        elif k < 0.5:
            out.append(f"{SOLVER[m]} removed {k:.2f}x the groove's {g:.3f} cm3: the pick did not cut its full "
                       f"groove (the rock deformed under it instead)")
        if _ok(ref) and ref > 2.0 * g and k <= 2.0:
            out.append(f"the reference's {ref:.2f} cm3 is {ref / g:.1f}x the groove: its cut chipped, this one did not")
    return out


def _se_causes(m, ld, sim, ref_lc, name="the reference"):
    """SE = Fc l / V: the ratio of two SEs is the ratio of their forces over the ratio of their volumes."""
    if not ref_lc:
        return []
    rf = _ratio(sim.get("fmean_kn"), ref_lc.get("fmean_kn"))
    rv = _ratio(sim.get("volume_cm3"), ref_lc.get("volume_cm3"))
    if not (_ok(rf) and _ok(rv)) or rv == 0:
        return []
    main = "the force" if abs(math.log(rf)) >= abs(math.log(rv)) else "the volume"
    return [f"SE = Fc l / V: the mean cutting force is {rf:.2f}x and the volume per mm {rv:.2f}x {name}'s, "
            f"so SE is {rf / rv:.2f}x; {main} dominates"]


def _ratio(a, b):
    return a / b if _ok(a) and _ok(b) and b != 0 else None


def _side_causes(m, lc):
    fs, fc = lc.get("fside_mean_kn"), lc.get("fmean_kn")
    if not (_ok(fs) and _ok(fc)) or fc == 0:
        return []
    why = " (the grains' random packing is not symmetric about the cut line)" if m == "dem" else ""
    return [f"{SOLVER[m]}'s mean side force is {fs / fc:+.0%} of its mean cutting force, where a cut symmetric "
            f"about its line has none on average{why}"]


def _empirical_causes(m, ld, value, ref):
    """The empirical peak-force estimates at the cut's depth (orientation, factor-two errors usual): where the run
    falls within a factor two of their range and the reference does not, the numbers say so."""
    est = ld.get("empirical_fmax_kn") or {}
    vals = [v for v in est.values() if _ok(v)]
    if not vals or not (_ok(value) and _ok(ref)):
        return []
    lo, hi = min(vals), max(vals)
    near = lambda x: lo / 2.0 <= x <= 2.0 * hi
    if near(value) and not near(ref):
        return [f"the empirical estimates (Evans 1984, Goktan 1997, Roxborough & Liu 1995) give a peak of "
                f"{lo:.2f}-{hi:.2f} kN at {ld['depth_of_cut_mm']:g} mm for this layer: {SOLVER[m]}'s {value:.2f} kN is "
                f"within a factor two of them, the reference's {ref:.2f} kN is {ref / hi:.1f}x their largest"]
    return []


def _force_causes(m, ld):
    return _input_calibration_causes(m, ld) + _resolution_causes(m, ld, "linear_cut")


# ------------------------------------------------------------------------------------------------ rows
def _row(section, key, label, unit, ref, ref_source, scatter_text, values, beyond_fn, cause_fn, uncs=None):
    uncs = uncs or {}
    row = {"section": section, "quantity": key, "label": label, "unit": unit, "reference": ref,
           "reference_source": ref_source, "scatter": scatter_text, "methods": {}, "causes": {}}
    for m, v in values.items():
        u = uncs.get(m)
        beyond = beyond_fn(v, u)
        row["methods"][m] = {"value": v, "unc95": u, "rel": _rel(v, ref), "beyond_scatter": beyond}
        if beyond:
            row["causes"][m] = cause_fn(m, v) or ["no cause found in the numbers: the difference is stated, not explained"]
    ms = list(values)
    if len(ms) == 2:
        a, b = ms
        rel, beyond = _between(values[a], uncs.get(a), values[b], uncs.get(b))
        row["between"] = {"pair": f"{a} vs {b}", "rel": rel, "beyond_scatter": beyond}
    return row


def reconcile_rows(ld):
    """The table's rows for one layer, from the layer data assembled by compare.report."""
    rows = []
    lab = ld["lab"]
    ms = list(ld["methods"])
    tol = ld["tolerance"]
    for key, label, unit in (("ucs_mpa", "virtual UCS", "MPa"), ("bts_mpa", "virtual BTS", "MPa"),
                             ("e_gpa", "virtual E", "GPa")):
        vals = {m: (ld["methods"][m].get("calibration") or {}).get(key) for m in ms}
        rows.append(_row("calibration", key, label, unit, lab.get(key), "Table 3", f"calibration tolerance {tol:.0%}",
                         vals, lambda v, u, r=lab.get(key): _beyond_point(v, None, r, tol),
                         lambda m, v, k=key: _calibration_causes(m, ld, k)))
    meas = ld["measured"]
    vals = {m: (ld["methods"][m].get("indentation") or {}).get("fmax_kn") for m in ms}
    lo, hi = meas["ci95"]
    rows.append(_row("indentation", "fmax_kn", "indentation F-max (before the first chip)", "kN", meas["mean"],
                     f"Table 4 (n = {meas['n']})", f"95 % CI of the mean {lo:.2f}-{hi:.2f} kN" if _ok(lo) else "n < 2: no CI",
                     vals, lambda v, u: _beyond_interval(v, None, lo, hi) if _ok(lo) else _beyond_point(v, None, meas["mean"]),
                     lambda m, v: _indentation_causes(m, ld, v, meas["mean"])))
    d = ld["edge_distance_mm"]
    n_lab = (ld.get("lab_chipping_numbers") or {}).get(ld.get("layer"))
    if _ok(n_lab):
        n_lo, n_hi = (chipping_number(x, lab.get("bts_mpa"), d) for x in (lo, hi))
        own = {m: chipping_number(v, (ld["methods"][m].get("calibration") or {}).get("bts_mpa"), d)
               for m, v in vals.items()}
        rows.append(_row("indentation", "chipping_number", f"F-max / (BTS d^2), d the {d:g} mm edge distance, each "
                         "with its own BTS", "-", n_lab, "Table 4 over Table 3's BTS",
                         f"the F-max CI over BTS d^2: {n_lo:.2f}-{n_hi:.2f}" if _ok(n_lo) else "n < 2: no CI", own,
                         lambda v, u: _beyond_interval(v, None, n_lo, n_hi) if _ok(n_lo) else _beyond_point(v, None, n_lab),
                         lambda m, v: _chipping_causes(m, ld, vals[m]) or
                         [f"{SOLVER[m]}'s chip takes {v / n_lab:.2f}x the lab's force per unit tensile strength"]))
    ref = ld.get("paper") or {}
    lcs = {m: ld["methods"][m].get("linear_cut") for m in ms if ld["methods"][m].get("linear_cut")}
    if lcs:
        scale = {m: (ld["reference_travel_mm"] / lc["travel_mm"] if lc.get("travel_mm") else math.nan) for m, lc in lcs.items()}
        for key, label, unit in LINEAR_CUT:
            vals, uncs = {}, {}
            for m, lc in lcs.items():
                v, u = lc.get(key), (ld["methods"][m].get("linear_cut_unc") or {}).get(key)
                if key == "volume_cm3":
                    v = v * scale[m] if _ok(v) else v
                    u = u * scale[m] if _ok(u) else u
                vals[m], uncs[m] = v, u
            r = ref.get(key)
            if key == "fside_mean_kn" and _ok(ref.get("fmean_kn")) and _ok(r):
                # a mean side force near zero: a relative difference means nothing, the scale is the cutting force
                allow = POINT_TOLERANCE * abs(ref["fmean_kn"])
                beyond = lambda v, u, r=r, allow=allow: (None if not _ok(v) else
                                                        abs(v - r) > max(allow, u if _ok(u) else 0.0))
                scat = f"{POINT_TOLERANCE:.0%} of the paper's mean Fc ({allow:.3g} kN), or the run's 95 % uncertainty"
            elif key == "fmax_kn" and ref.get("fmax_min_kn") is not None:
                lo_, hi_ = ref["fmax_min_kn"], ref["fmax_max_kn"]
                beyond = lambda v, u, lo_=lo_, hi_=hi_: _beyond_interval(v, u, lo_, hi_)
                scat = f"the paper's cycle peaks {lo_:g}-{hi_:g} kN"
            else:
                beyond = lambda v, u, r=r: _beyond_point(v, u, r)
                scat = f"none given: the run's 95 % uncertainty, at least {POINT_TOLERANCE:.0%}"
            if key == "volume_cm3":
                cause = lambda m, v, r=r: _volume_causes(m, ld, v, r, lcs[m]) + _force_causes(m, ld)
            elif key in ("se_kwh_m3", "icr_m3_h"):
                cause = lambda m, v: _se_causes(m, ld, {**lcs[m], "volume_cm3": lcs[m]["volume_cm3"] * scale[m]}, ref,
                                                "the paper")
            elif key == "fside_mean_kn":
                cause = lambda m, v: _side_causes(m, lcs[m]) + _force_causes(m, ld)
            elif key == "fmax_kn":
                cause = lambda m, v, r=r: _force_causes(m, ld) + _empirical_causes(m, ld, v, r)
            else:
                cause = lambda m, v: _force_causes(m, ld)
            src = "the paper's PFC3D cut" if r is not None else "no reference"
            rows.append(_row("linear cut", key, label, unit, r, src, scat if r is not None else "-", vals,
                             beyond if r is not None else (lambda v, u: None), cause, uncs))
        field = ld.get("field")
        if field:
            vals = {m: lc.get("icr_m3_h") for m, lc in lcs.items()}
            uncs = {m: (ld["methods"][m].get("linear_cut_unc") or {}).get("icr_m3_h") for m in lcs}
            f = field["cutting_rate_m3_h"]
            rows.append(_row("field", "icr_m3_h", "ICR against the field's cutting rate", "m3/h", f,
                             "field (5 m/day, 4 x 3.5 m, 4 h)", f"none given: the run's 95 % uncertainty, at least "
                             f"{POINT_TOLERANCE:.0%}", vals, lambda v, u: _beyond_point(v, u, f),
                             lambda m, v: [f"ICR = k P / SE follows SE ({lcs[m].get('se_kwh_m3', math.nan):.1f} kWh/m3 "
                                           f"gives {v:.1f} m3/h with k = {ld['energy_transfer_ratio']:g}, P = "
                                           f"{ld['cutting_power_kw']:g} kW)"], uncs))
    _between_causes(rows, ld, lcs if lcs else {})
    return rows


def _between_causes(rows, ld, lcs):
    """Sentences for the differences between the two methods that are larger than their scatter."""
    for row in rows:
        b = row.get("between")
        if not b or not b["beyond_scatter"]:
            continue
        a, c = b["pair"].split(" vs ")
        va, vc = row["methods"][a]["value"], row["methods"][c]["value"]
        out = []
        if row["section"] == "linear cut" and row["quantity"] == "volume_cm3":
            g = groove_volume_cm3(ld["depth_of_cut_mm"], ld["tip_angle_deg"], ld["reference_travel_mm"])
            out.append(f"{SOLVER[a]} removed {va / g:.1f}x the groove's volume, {SOLVER[c]} {vc / g:.1f}x")
            ch = {x: ld["methods"][x].get("linear_cut_chips_cm3") for x in (a, c)}
            out.append("chips: " + ", ".join(f"{SOLVER[x]} " + (f"{v:.3f} cm3" if _ok(v) else "not reported")
                                            for x, v in ch.items()))
        elif row["section"] in ("linear cut", "field") and row["quantity"] in ("se_kwh_m3", "icr_m3_h") and \
                a in lcs and c in lcs:
            out += _se_causes(a, ld, lcs[a], lcs[c], SOLVER[c])
        elif row["section"] == "calibration":
            out += _calibration_causes(a, ld, row["quantity"]) + _calibration_causes(c, ld, row["quantity"])
        else:
            for x in (a, c):
                out += [f"{SOLVER[x]}: {s}" for s in _input_calibration_causes(x, ld)]
        b["causes"] = out or ["no cause found in the numbers: the difference is stated, not explained"]
