"""`rockcut report`: the study report, per layer and per method, as one self-contained HTML page and a JSON
file with every number on it.

The runs (indentation and linear cut, per layer, method and seed) go through compare/batch.py in one batch:
through Dask, cached by input hash in the caller's cache, so that an interrupted report resumes and a second
report reuses the first's runs; a failed run is named on the page and does not stop the others. Per layer the
page shows the calibration against Table 3, the indentation curves against Table 4, the linear cut (forces,
volume and cracks against travel), 3D renders of the last VTK snapshot (compare/report_render.py), the
velocity study where its runs are in the cache, the reconciliation table with the causes that the numbers
support (compare/report_causes.py) and the class by Table 6's rule. docs/report.md describes each figure.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

from . import figures, units
from .batch import Job, cache_dir, cached, connect, job_key, run_batch
from .case import load_study, with_model
from .classify import classify
from .provenance import provenance, utc_now
from .empirical import all_estimates
from .errors import RockcutError
from .chipping import lab_chipping, uniform_windows
from .report_causes import reconcile_rows
from .report_uncertainty import linear_cut as linear_cut_uncertainty
from .report_uncertainty import over_seeds
from .report_vtk import snapshots, write_pvd
from .runner import CALIBRATION_TOLERANCE, METHODS, cached_calibration, write_json
from .stats import describe

TESTS = ("indentation", "linear_cut")
VELOCITIES = (0.25, 0.5, 1.0, 2.0, 4.0)       # the velocity study's speeds, m/s (found in the cache, not run here)
INDENTATION_VELOCITIES = (0.125, 0.25, 0.5, 1.0, 2.0)  # the same for the indentation
DEM_SNAPSHOTS = 4                              # demcut's default vtk_snapshots (its snapshot names carry the number only)


def parse_layers(text, study):
    """'all' or 'L1,L2,...' (checked against the study) -> list of layer names; None -> the default layer."""
    if text is None:
        return [study.default_layer]
    if text.strip() == "all":
        return list(study.layers)
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise RockcutError(f"--layers {text!r}: expected 'all' or comma-separated layer names")
    for n in names:
        study.layer(n)
    return list(dict.fromkeys(names))


def parse_seeds(text):
    """'0-4' or '0,2,5' or '3' -> sorted list of seeds."""
    if text is None:
        return [0]
    seeds = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                seeds += range(lo, hi + 1)
            else:
                seeds.append(int(part))
    except ValueError:
        raise RockcutError(f"--seeds {text!r}: expected a range like 0-4 or a list like 0,2,5") from None
    if not seeds or any(not 0 <= s < 2 ** 31 for s in seeds) or len(seeds) > 1000:
        raise RockcutError(f"--seeds {text!r}: expected seeds in [0, 2^31), at most 1000 of them")
    return sorted(set(seeds))


def parse_methods(text):
    methods = [m.strip() for m in (text or "dem,fem").split(",") if m.strip()]
    for m in methods:
        if m not in METHODS:
            raise RockcutError(f"--methods {text!r}: expected a comma-separated list of {', '.join(METHODS)}")
    return list(dict.fromkeys(methods))


def report_jobs(study, layers, methods, fidelity, seeds):
    return [Job.make("run", study.folder, layer, m, t, fidelity, seed=s, model=study.model_overrides)
            for layer in layers for m in methods for t in TESTS for s in seeds]


def _velocity_runs(study, layer, methods, fidelity, test="linear_cut"):
    """{method: [(v, a, b, cached result)]} of the runs of `test` at the study's speeds found in the cache: a, b
    are the mean cutting force (kN) and cut volume (cm3) of a linear cut, the F-max (kN) and its depth (mm) of an
    indentation."""
    out = {}
    default_v = study.test_setup(test, fidelity)["velocity_m_s"]
    keys = ("fmean_kn", "volume_cm3") if test == "linear_cut" else ("fmax_kn", "depth_at_fmax_mm")
    for m in methods:
        pts = []
        for v in (None, *(VELOCITIES if test == "linear_cut" else INDENTATION_VELOCITIES)):  # None: the set-up's
            job = Job.make("run", study.folder, layer, m, test, fidelity, velocity=v, model=study.model_overrides)
            try:
                r = cached(job_key(job, study))
            except RockcutError:
                r = None
            speed = default_v if v is None else v
            if r is not None and all(p[0] != speed for p in pts):
                pts.append((speed, r.get(keys[0]), r.get(keys[1]), r))
        if len(pts) >= 2:                          # the set-up's speed alone is no study
            out[m] = pts
    return out


def speed_warning(points, setup_speed):
    """The indentation's warning about the simulated pick speed: what the cached runs at other speeds say
    (points [(v m/s, F-max kN, depth mm)]), or, with none, that the answer comes from one speed."""
    if not points:
        return (f"indentation: F-max comes from one simulated pick speed ({setup_speed:g} m/s). Neither solver's "
                "law has a rate, yet F-max moves with that speed through the rock's inertia (femcut/README.md, "
                "demcut/README.md): runs of this layer at other speeds (rockcut run ... --test indentation "
                "--velocity V) put the trend here")
    pts = sorted(p for p in points if isinstance(p[1], (int, float)))
    own = next((p for p in pts if p[0] == setup_speed), None)
    other = next((p for p in pts if p[0] != setup_speed), None)
    if own is None or other is None or not other[1]:
        return None
    change = own[1] / other[1] - 1.0
    return (f"indentation: F-max at the set-up's {setup_speed:g} m/s is {own[1]:.3g} kN, {abs(change) * 100:.0f} % "
            f"{'above' if change >= 0 else 'below'} the {other[1]:.3g} kN at {other[0]:g} m/s (runs in the cache): "
            "the simulated speed is part of this answer")


def _history(key):
    path = cache_dir() / key / "history.csv"
    try:
        return figures.read_history(path.read_text())
    except OSError:
        return {}


def _collect_vtk(entry, study, out, fidelity):
    """Copy a run's snapshots (kept in the cache by the batch) beside the report with a .pvd; [(t, part, path)]."""
    job, key = entry["job"], entry["key"]
    setup = study.test_setup(job.test, fidelity)
    total = setup.get("travel_mm") if job.test == "linear_cut" else setup.get("max_depth_mm")
    src = snapshots(cache_dir() / key, total, DEM_SNAPSHOTS)
    if any(p.name.endswith("_final.vtu") for _, _, p in src):      # femcut's last snapshot: at the run's end
        end = _history(key).get("displacement_mm")
        if end is not None and len(end):
            src = snapshots(cache_dir() / key, float(end[-1]), DEM_SNAPSHOTS)
    if not src:
        return []
    folder = out / "vtk" / job.layer / f"{job.method}_{job.test}_s{job.seed}"
    folder.mkdir(parents=True, exist_ok=True)
    entries = []
    for t, part, path in src:
        dest = folder / path.name
        shutil.copyfile(path, dest)
        entries.append((t, part, dest))
    write_pvd(folder / f"{job.method}_{job.test}.pvd", entries)
    return entries


def _per_method(study, layer, method, fidelity, seeds, by, out, render):
    """The numbers of one method on one layer (seed mean where there are several), and its figures' data."""
    lay = study.layer(layer)
    lc_setup = study.test_setup("linear_cut", fidelity)
    got = {"failed": [], "histories": {}, "vtk": {}, "renders": {}}
    per_test = {}
    for test in TESTS:
        entries = [by[(layer, method, test, s)] for s in seeds]
        for e in entries:
            if e["result"] is None:
                got["failed"].append({"run": e["job"].label, "error": e["error"] or "not run (interrupted)"})
        ok = [e for e in entries if e["result"] is not None]
        if not ok:
            continue
        first = ok[0]
        got["histories"][test] = _history(first["key"])
        if len(ok) == 1:
            per_test[test] = dict(first["result"])
        else:
            merged = dict(first["result"])
            spread = {}
            for k, v in first["result"].items():
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    mean, half, n = over_seeds([e["result"].get(k) for e in ok])
                    merged[k], spread[k] = mean, half
            merged["seeds"] = [e["job"].seed for e in ok]
            merged["seed_ci95_half"] = spread
            per_test[test] = merged
        entries_vtk = _collect_vtk(first, study, out, fidelity)
        got["vtk"][test] = [str(p.relative_to(out)) for _, _, p in entries_vtk]
        if entries_vtk:
            got["vtk"][f"{test}_pvd"] = str((out / "vtk" / layer / f"{method}_{test}_s{first['job'].seed}" /
                                             f"{method}_{test}.pvd").relative_to(out))
    cal = None
    for test in TESTS:
        if test in per_test:
            cal = dict(per_test[test].get("calibration") or {})
            break
    full = cached_calibration(study, layer, method, fidelity, seeds[0])
    if full is not None and cal is not None:
        cal.update({k: full[0].get(k) for k in ("ucs_bts_ratio", "notes", "rel_error", "tolerance")})
    got["calibration"] = cal
    got["indentation"] = per_test.get("indentation")
    got["linear_cut"] = per_test.get("linear_cut")
    h = got["histories"].get("linear_cut") or {}
    if got["linear_cut"] is not None:
        lc = got["linear_cut"]
        unc = linear_cut_uncertainty(lc, h, lc_setup["steady_from_mm"], lc_setup["drop_fraction"])
        if lc.get("seed_ci95_half"):
            unc = {k: lc["seed_ci95_half"].get(k) if lc["seed_ci95_half"].get(k) is not None else v
                   for k, v in unc.items()}
            got["linear_cut_unc_kind"] = f"Student-t 95 % over {len(lc['seeds'])} seeds"
        else:
            got["linear_cut_unc_kind"] = "within one run (steady-stage block means, V slope); seed scatter not in it"
        got["linear_cut_unc"] = unc
        chips = h.get("chip_volume_cm3")
        got["linear_cut_chips_cm3"] = float(chips[-1]) if chips is not None and len(chips) else lc.get("chip_volume_cm3")
    got["warnings"] = [f"{test}: {w}" for test in TESTS for w in (per_test.get(test) or {}).get("warnings") or []]
    lc = got["linear_cut"] or {}
    if lc and isinstance(lc.get("fmean_kn"), (int, float)) and lc["fmean_kn"] <= 0.0:
        got["warnings"].append(f"linear_cut: the mean cutting force over the steady stage (from "
                               f"{lc_setup['steady_from_mm']:g} mm) is {lc['fmean_kn']:.3g} kN: the pick touched no rock "
                               "there, so SE and ICR say nothing about this rock")
    ind = got["indentation"] or {}
    se = (got["linear_cut"] or {}).get("se_kwh_m3")
    if lc and isinstance(lc.get("fmean_kn"), (int, float)) and lc["fmean_kn"] <= 0.0:
        se = None                                   # not a specific energy: no class from it
    if ind.get("fmax_kn") is None or (cal or {}).get("ucs_mpa") is None:
        c = {"class": None, "class_strict": None, "levels": {}, "disagree": False,
             "reason": "no class: Table 6's rule needs the method's UCS and indentation F-max"}
    else:
        c = classify(cal["ucs_mpa"], ind["fmax_kn"], se if se is not None and math.isfinite(se) else None)
    got["class"] = {**c, "basis": "virtual UCS and indentation F-max (Table 6's rule); strict adds the cut's SE",
                    "published": lay.properties.get("published_class")}
    return got


def _layer(study, layer, methods, fidelity, seeds, by, out, render):
    lay = study.layer(layer)
    specimens = [s.fmax_kn for s in study.specimens_of(layer)]
    meas = describe(specimens)
    ind_setup, lc_setup = study.test_setup("indentation", fidelity), study.test_setup("linear_cut", fidelity)
    pick, rh = study.setups["pick"], study.setups["roadheader"]
    ref = lay.paper_simulation
    data = {"layer": layer, "fidelity": fidelity, "seeds": list(seeds),
            "lab": {k: lay.properties.get(k) for k in ("ucs_mpa", "bts_mpa", "e_gpa", "cohesion_mpa",
                                                      "friction_angle_deg", "density_g_cm3", "poisson")},
            "specimens_kn": specimens,
            "measured": {"mean": meas.mean, "ci95": list(meas.ci95), "n": meas.n, "std": meas.std, "cv": meas.cv},
            "paper": ref, "field": lay.field_rate,
            "published": {"class": lay.properties.get("published_class"),
                          "se_kwh_m3": lay.properties.get("published_se_kwh_m3"),
                          "icr_m3_h": lay.properties.get("published_icr_m3_h")},
            "tolerance": CALIBRATION_TOLERANCE, "resolution_mm": lc_setup["resolution_mm"],
            "tip_radius_mm": pick["tip_radius_mm"], "tip_angle_deg": pick["tip_angle_deg"],
            "depth_of_cut_mm": lc_setup["depth_of_cut_mm"], "steady_from_mm": lc_setup["steady_from_mm"],
            "travel_mm": lc_setup["travel_mm"], "reference_travel_mm": (ref or {}).get("travel_mm", lc_setup["travel_mm"]),
            "indentation_depth_mm": ind_setup["max_depth_mm"], "edge_distance_mm": ind_setup["edge_distance_mm"],
            "joint_spacing_mm": lay.densest_joint_spacing_mm if lay.joint_sets else None,
            "joint_level": lay.properties.get("joint_spacing_level"),
            "energy_transfer_ratio": rh["energy_transfer_ratio"], "cutting_power_kw": rh["cutting_power_kw"],
            "lab_chipping_numbers": {k: n for k, (n, _) in lab_chipping(study, ind_setup["edge_distance_mm"]).items()},
            "methods": {}}
    est = all_estimates(lay.bts_mpa * units.MPA, lay.ucs_mpa * units.MPA, lc_setup["depth_of_cut_mm"] * units.MM,
                        pick["tip_angle_deg"], pick["friction"])
    data["empirical_fmax_kn"] = {k: v / units.KN for k, v in est.items()}
    for m in methods:
        data["methods"][m] = _per_method(study, layer, m, fidelity, seeds, by, out, render)
    data["reconciliation"] = reconcile_rows(data)
    data["velocity"] = {m: [(v, f, vol) for v, f, vol, _ in pts]
                        for m, pts in _velocity_runs(study, layer, methods, fidelity).items()}
    data["indentation_velocity"] = {m: [(v, f, d) for v, f, d, _ in pts]
                                    for m, pts in _velocity_runs(study, layer, methods, fidelity, "indentation").items()}
    for m, g in data["methods"].items():
        if (g.get("indentation") or {}).get("fmax_kn") is not None:
            w = speed_warning(data["indentation_velocity"].get(m), ind_setup["velocity_m_s"])
            if w:
                g["warnings"].append(w)
    return data


def figures_for(ld, render=True, out=None):
    """{name: PNG bytes} of one layer, and the fits they drew (into ld['figures'])."""
    ms = ld["methods"]
    pngs = {}
    ind = {m: ms[m]["histories"].get("indentation") for m in ms}
    if any(ind.values()):
        pngs["indentation"] = figures.indentation(
            ind, ld["specimens_kn"], ld["measured"]["mean"], ld["measured"]["ci95"],
            {m: (ms[m].get("indentation") or {}).get("fmax_kn") for m in ms})
    lc = {m: ms[m]["histories"].get("linear_cut") for m in ms}
    fits = {}
    if any(lc.values()):
        pngs["cut_forces"] = figures.cut_forces(lc)
        pngs["cut_volume"], fits = figures.cut_volume(lc, ld["steady_from_mm"])
        pngs["cut_cracks"] = figures.crack_counts(lc)
    if any(ind.values()):
        pngs["indentation_cracks"] = figures.crack_counts(ind, "indentation depth (mm)")
    if ld.get("velocity"):
        pngs["velocity"] = figures.velocity(ld["velocity"])
    ld["volume_fits"] = fits
    return pngs


def render_layer(ld, out, render=True):
    """3D renders per method (linear cut, else indentation): {method: {damage, fragments, error, run}}."""
    from .report_render import render_run
    from .report_vtk import read_pvd
    res = {}
    for m, g in ld["methods"].items():
        test = "linear_cut" if g["vtk"].get("linear_cut_pvd") else "indentation" if g["vtk"].get("indentation_pvd") else None
        if not render:
            res[m] = {"error": "rendering switched off (--no-render)", "damage": None, "fragments": None}
            continue
        if test is None:
            res[m] = {"error": "no VTK snapshots reached the report (the batch returned none for this run)",
                      "damage": None, "fragments": None}
            continue
        entries = read_pvd(out / g["vtk"][f"{test}_pvd"])
        r = render_run(m, entries, out / "renders", f"{ld['layer']}_{m}_{test}")
        r["test"] = test
        res[m] = r
    return res


def write_figures(folder, layer, pngs):
    """Each figure of the page also as a file, DIR/figures/<layer>_<figure>.png, to be used elsewhere."""
    folder.mkdir(parents=True, exist_ok=True)
    for fig, png in pngs.items():
        if png is not None:
            (folder / f"{layer}_{fig}.png").write_bytes(png)


def build_report(study_folder, layers=None, fidelity="coarse", methods=("dem", "fem"), out="report", seeds=(0,),
                 scheduler=None, workers=None, client=None, progress=True, render=True, log=print, model=None):
    """Run (or take from the cache) every run of the report, then write out/report.json and out/report.html.

    `model`: {key: value} of setups.toml's [model] switches to replace (the --model options)."""
    from .report_html import write_html
    from .report_summary import study_rows, summary_paragraph
    study = with_model(load_study(study_folder), model)
    started = utc_now()
    layers = list(layers or [study.default_layer])
    for name in layers:
        study.layer(name)
    study.test_setup("linear_cut", fidelity)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = report_jobs(study, layers, methods, fidelity, list(seeds))
    own = client is None and scheduler is None
    if own and any(cached(job_key(j, study)) is None for j in jobs):
        client = connect(None, workers)
    try:
        entries, stats = run_batch(jobs, scheduler=scheduler, workers=workers, client=client, progress=progress,
                                   label=f"report {study.folder.name}")
    finally:
        if own and client is not None:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    by = {(e["job"].layer, e["job"].method, e["job"].test, e["job"].seed): e for e in entries}
    report = {"study": study.name, "folder": str(study.folder), "fidelity": fidelity, "methods": list(methods),
              "model": dict(study.model), "model_overrides": dict(study.model_overrides),
              "seeds": list(seeds), "layers": {}, "batch": stats,
              "failed": [{"run": e["job"].label, "key": e["key"], "error": e["error"] or "not run (interrupted)"}
                         for e in entries if e["result"] is None]}
    pngs = {}
    for name in layers:
        ld = _layer(study, name, methods, fidelity, list(seeds), by, out, render)
        pngs[name] = figures_for(ld)
        write_figures(out / "figures", name, pngs[name])
        ld["renders"] = render_layer(ld, out, render)
        for g in ld["methods"].values():          # the curves as drawn, so that report.json holds every number
            g["history"] = {t: {k: v.tolist() for k, v in h.items()} for t, h in g.pop("histories", {}).items()}
        report["layers"][name] = ld
    report["interrupted"] = bool(stats.get("interrupted"))
    if report["interrupted"]:
        report["partial"] = ("interrupted: the runs listed under failed as 'not run (interrupted)' are missing; the "
                             "same command resumes from the cache")
    report["provenance"] = provenance(None, None, started)
    edge = study.test_setup("indentation", fidelity)["edge_distance_mm"]
    report["chipping_windows"] = {"edge_distance_mm": edge, "windows": [
        {"layers": names, "n_low": lo, "n_high": hi} for names, (lo, hi) in uniform_windows(lab_chipping(study, edge))]}
    report["table"] = study_rows(report)
    report["summary"] = summary_paragraph(report)
    write_json(out / "report.json", report)
    write_html(out / "report.html", report, pngs)
    log(f"rockcut report: {len(layers)} layer(s), {len(methods)} method(s), {fidelity}: {stats['runs']} run(s) made, "
        f"{stats['cached']} from the cache, {len(report['failed'])} failed, {stats['wall_s']:.0f} s -> "
        f"{out}/report.html, {out}/report.json")
    for f in report["failed"]:
        log(f"  failed: {f['run']}: {f['error']}")
    return report
