"""report.html: one self-contained page (CSS inline, every picture embedded as a base64 PNG)."""
from __future__ import annotations

import base64
import html
import math
from pathlib import Path

from .report_causes import SOLVER

CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:3px 7px;vertical-align:top}
th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}.bad{color:#b00}.fail{background:#fdd}
.note{color:#555;font-size:0.9em}.missing{border:1px dashed #b00;padding:1em;color:#b00;display:inline-block;width:520px}
figure{display:inline-block;margin:0.4em;vertical-align:top}figcaption{font-size:0.85em;color:#444;max-width:620px}
ul.c{margin:0.2em 0 0.2em 1em;padding:0;font-size:0.9em}"""


def _e(x):
    return html.escape(str(x))


def _num(x, fmt=".2f"):
    if x is None or isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        return "-"
    return format(x, fmt)


def _pm(v, u, fmt=".2f"):
    return _num(v, fmt) + (f" &plusmn; {_num(u, fmt)}" if isinstance(u, (int, float)) and u is not None
                           and math.isfinite(u) else "")


def _img(png, caption):
    b64 = base64.b64encode(png).decode("ascii")
    return f'<figure><img src="data:image/png;base64,{b64}" alt="{_e(caption)}"><figcaption>{_e(caption)}</figcaption></figure>'


def _missing(text):
    return f'<div class="missing">{_e(text)}</div>'


def _study_table(report):
    ms = report["methods"]
    head = ("<tr><th rowspan=2>layer</th><th rowspan=2>UCS MPa</th><th rowspan=2>lab F-max kN (95 % CI)</th>"
            "<th rowspan=2>published class</th>" +
            "".join(f"<th colspan=5>{_e(SOLVER[m])}</th>" for m in ms) + "</tr><tr>" +
            "".join("<th>virtual UCS MPa</th><th>F-max kN</th><th>class (strict)</th><th>SE kWh/m3</th>"
                    "<th>ICR m3/h</th>" for _ in ms) + "</tr>")
    body = []
    for r in report["table"]:
        lo, hi = r["lab_fmax_ci95_kn"]
        cells = [f"<td>{_e(r['layer'])}</td>", f"<td class=n>{_num(r['ucs_mpa'])}</td>",
                 f"<td class=n>{_num(r['lab_fmax_kn'])} ({_num(lo)}-{_num(hi)})</td>",
                 f"<td>{_e(r['published_class'] or '-')}</td>"]
        for m in ms:
            v = r["methods"].get(m, {})
            cls = f"{v.get('class') or '-'} ({v.get('class_strict') or '-'})"
            mark = "" if v.get("class") == r["published_class"] else " class=bad"
            fail = " class=fail" if v.get("failed") else ""
            cells += [f"<td class=n{fail}>{_num(v.get('virtual_ucs_mpa'))}</td>",
                      f"<td class=n{fail}>{_num(v.get('fmax_kn'))}</td>", f"<td{mark}>{_e(cls)}</td>",
                      f"<td class=n>{_pm(v.get('se_kwh_m3'), v.get('se_ci95_half'), '.1f')}</td>",
                      f"<td class=n>{_pm(v.get('icr_m3_h'), v.get('icr_ci95_half'), '.1f')}</td>"]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table>{head}{''.join(body)}</table>"


def _calibration(ld):
    ms = list(ld["methods"])
    rows = []
    for key, label in (("ucs_mpa", "UCS MPa"), ("bts_mpa", "BTS MPa"), ("e_gpa", "E GPa"), ("friction_angle_deg", "phi deg")):
        cells = [f"<td>{label}</td>", f"<td class=n>{_num(ld['lab'].get(key))}</td>"]
        for m in ms:
            cal = ld["methods"][m].get("calibration") or {}
            if key == "friction_angle_deg":
                cells.append("<td class=note>not calibrated (the fit is to UCS, BTS, E)</td>")
                continue
            v, t = cal.get(key), (cal.get("targets") or {}).get(key)
            rel = f" ({v / t - 1:+.1%})" if isinstance(v, (int, float)) and t else ""
            cells.append(f"<td class=n>{_num(v)}{rel}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    head = "<tr><th>property</th><th>Table 3</th>" + "".join(f"<th>{_e(SOLVER[m])}</th>" for m in ms) + "</tr>"
    notes = "".join(f"<p class=note>{_e(SOLVER[m])}: {_e(g['calibration']['notes'])}</p>" for m, g in ld["methods"].items()
                    if g.get("calibration") and g["calibration"].get("notes"))
    return f"<table>{head}{''.join(rows)}</table>{notes}"


def _reconciliation(ld):
    ms = list(ld["methods"])
    head = ("<tr><th>section</th><th>quantity</th><th>unit</th><th>reference</th><th>scatter</th>" +
            "".join(f"<th>{_e(SOLVER[m])} (vs ref.)</th>" for m in ms) +
            ("<th>between methods</th>" if len(ms) == 2 else "") + "<th>stated causes</th></tr>")
    body = []
    for row in ld["reconciliation"]:
        cells = [f"<td>{_e(row['section'])}</td>", f"<td>{_e(row['label'])}</td>", f"<td>{_e(row['unit'])}</td>",
                 f"<td class=n>{_num(row['reference'])}<br><span class=note>{_e(row['reference_source'])}</span></td>",
                 f"<td class=note>{_e(row['scatter'])}</td>"]
        for m in ms:
            v = row["methods"].get(m)
            if v is None:
                cells.append("<td>-</td>")
                continue
            rel = f" ({v['rel']:+.0%})" if v.get("rel") is not None else ""
            mark = " class='n bad'" if v.get("beyond_scatter") else " class=n"
            cells.append(f"<td{mark}>{_pm(v['value'], v.get('unc95'), '.3g')}{rel}</td>")
        b = row.get("between")
        if len(ms) == 2:
            cells.append(f"<td class=n>{'-' if not b or b['rel'] is None else format(b['rel'], '+.0%')}"
                         f"{' *' if b and b['beyond_scatter'] else ''}</td>")
        causes = []
        for m, cs in row["causes"].items():
            causes += [f"<li><b>{_e(SOLVER[m])}</b>: {_e(c)}</li>" for c in cs]
        if b and b.get("causes"):
            causes += [f"<li><b>{_e(b['pair'])}</b>: {_e(c)}</li>" for c in b["causes"]]
        cells.append(f"<td><ul class=c>{''.join(causes)}</ul></td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<table>{head}{''.join(body)}</table><p class=note>Red: the difference from the reference is larger than "
            "the scatter; * the two methods differ by more than their combined uncertainty (or 10 % without one).</p>")


def _classes(ld):
    rows = []
    for m, g in ld["methods"].items():
        c = g["class"]
        lv = c.get("levels") or {}
        lc = g.get("linear_cut") or {}
        u = g.get("linear_cut_unc") or {}
        rows.append(f"<tr><td>{_e(SOLVER[m])}</td><td>{_e(lv.get('ucs_mpa') or '-')}</td><td>{_e(lv.get('fmax_kn') or '-')}</td>"
                    f"<td>{_e(lv.get('se_kwh_m3') or '-')}</td><td><b>{_e(c['class'] or '-')}</b></td>"
                    f"<td>{_e(c['class_strict'] or '-')}</td><td>{_e(c['published'] or '-')}</td>"
                    f"<td class=n>{_pm(lc.get('se_kwh_m3'), u.get('se_kwh_m3'), '.2f')}</td>"
                    f"<td class=n>{_pm(lc.get('icr_m3_h'), u.get('icr_m3_h'), '.1f')}</td></tr>")
    field = (ld.get("field") or {}).get("cutting_rate_m3_h")
    kinds = "; ".join(f"{SOLVER[m]}: {g.get('linear_cut_unc_kind')}" for m, g in ld["methods"].items() if g.get("linear_cut_unc_kind"))
    return ("<table><tr><th>method</th><th>UCS level</th><th>F-max level</th><th>SE level</th><th>class (Table 6 rule)</th>"
            "<th>strict</th><th>published</th><th>SE kWh/m3 (95 %)</th><th>ICR m3/h (95 %)</th></tr>" + "".join(rows) +
            f"</table><p class=note>Table 6's rule: the worse of the virtual UCS's and the indentation F-max's bands; strict "
            f"adds the cut's SE band. Published SE {_num(ld['published']['se_kwh_m3'])}, ICR "
            f"{_num(ld['published']['icr_m3_h'], '.1f')} m3/h; field rate {_num(field, '.1f')} m3/h. "
            f"Uncertainty: {_e(kinds or '-')}.</p>")


def _layer_section(ld, pngs):
    name = ld["layer"]
    parts = [f"<h2 id='layer-{_e(name)}'>Layer {_e(name)}</h2>"]
    fails = [f for g in ld["methods"].values() for f in g["failed"]]
    if fails:
        parts.append("<p class=bad>Failed runs: " + "; ".join(f"{_e(f['run'])}: {_e(f['error'])}" for f in fails) + "</p>")
    warns = [f"{SOLVER[m]} {w}" for m, g in ld["methods"].items() for w in g.get("warnings") or []]
    if warns:
        parts.append("<p class=bad>Warnings:</p><ul class=c>" + "".join(f"<li>{_e(w)}</li>" for w in warns) + "</ul>")
    parts.append("<h3>Calibration against Table 3</h3>" + _calibration(ld))
    parts.append("<h3>Indentation</h3>")
    parts.append(_img(pngs["indentation"], "Indentation force against depth per method; lab F-max: mean (line), 95 % CI "
                      "of the mean (band), specimens (x at the right edge); dotted: each method's F-max before its first chip")
                 if "indentation" in pngs else _missing("no indentation run finished"))
    if "indentation_cracks" in pngs:
        parts.append(_img(pngs["indentation_cracks"], "Indentation: tensile (solid) and shear (dashed) cracks against depth"))
    if ld.get("indentation_velocity"):
        parts.append("<p>Indentation F-max against the simulated pick speed (runs found in the cache):</p><ul class=c>" +
                     "".join(f"<li>{_e(SOLVER[m])}: " + "; ".join(f"{_num(v, 'g')} m/s: {_num(f, '.3f')} kN at "
                                                              f"{_num(d, '.2f')} mm" for v, f, d in sorted(pts)) + "</li>"
                             for m, pts in ld["indentation_velocity"].items()) + "</ul>")
    parts.append("<h3>Linear cut</h3>")
    if "cut_forces" in pngs:
        parts.append(_img(pngs["cut_forces"], "Cutting, normal and side force against travel (the study's Fig. 9)"))
        fits = ld.get("volume_fits") or {}
        parts.append(_img(pngs["cut_volume"], "Cut volume against travel, with the steady stage's linear fit (Fig. 12): " +
                          "; ".join(f"{SOLVER[m]} R^2 = {_num(f['r2'], '.3f')}" for m, f in fits.items())))
        parts.append(_img(pngs["cut_cracks"], "Linear cut: tensile (solid) and shear (dashed) cracks against travel"))
    else:
        parts.append(_missing("no linear cut finished"))
    parts.append("<h3>3D: damage and cracks, fragments (Figs. 10-11 analogue)</h3>")
    for m, r in (ld.get("renders") or {}).items():
        row = [f"<p><b>{_e(SOLVER[m])}</b>{' (' + _e(r.get('test')) + ', last snapshot at ' + _num(r.get('travel_mm')) + ' mm)' if r.get('test') else ''}"
               f"{' &middot; ParaView: ' + _e(ld['methods'][m]['vtk'].get(r.get('test', '') + '_pvd', '')) if r.get('test') else ''}</p>"]
        for k, cap in (("damage", "damage / cracks"), ("fragments", "removed rock / fragments")):
            if r.get(k) and Path(r[k]).is_file():
                row.append(_img(Path(r[k]).read_bytes(), f"{SOLVER[m]}: {cap}"))
            else:
                row.append(_missing(f"{SOLVER[m]} {cap}: {r.get('error') or 'no picture'}"))
        parts.append("<div>" + "".join(row) + "</div>")
    if "velocity" in pngs:
        parts.append("<h3>Velocity study</h3>" + _img(pngs["velocity"], "Mean cutting force and cut volume against the "
                                                       "pick's speed (runs found in the cache)"))
    parts.append("<h3>Reconciliation</h3>" + _reconciliation(ld))
    parts.append("<h3>Cuttability class, SE and ICR</h3>" + _classes(ld))
    return "".join(parts)


def write_html(path, report, pngs):
    layers = "".join(_layer_section(ld, pngs.get(name, {})) for name, ld in report["layers"].items())
    failed = ""
    if report["failed"]:
        failed = "<p class=bad>Failed runs: " + "; ".join(f"{_e(f['run'])}: {_e(f['error'])}" for f in report["failed"]) + "</p>"
    b = report.get("batch") or {}
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>rockcut report: {_e(report['study'])}</title>"
            f"<style>{CSS}</style></head><body><h1>{_e(report['study'])}: cuttability report</h1>"
            f"<p>{_e(report['summary'])}</p>{failed}<h2>Study</h2>{_study_table(report)}"
            f"<p class=note>Runs: {b.get('runs', 0)} made, {b.get('cached', 0)} from the cache, {b.get('failed', 0)} failed; "
            f"{_num(b.get('wall_s'), '.0f')} s. Every number on this page is in report.json.</p>{layers}</body></html>")
    Path(path).write_text(page)
