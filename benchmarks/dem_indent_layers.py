"""Indentation of the five layers against Table 4 (mean and 95 % CI of five specimens): one calibrated
material per layer (benchmarks/results/dem_calibration_<fidelity>.json, made by
dem_calibrate_layers.py, seed 0: the material), five packings (seeds 0-4: the specimens), the study's
set-up and compare's metrics (build_inputs, summarize_indentation). Writes
benchmarks/results/dem_indent_<fidelity>/<layer>_<seed>.json per run (so runs can go in parallel
processes) and the summary benchmarks/results/dem_indent_layers_<fidelity>.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_indent_layers.py [coarse] [0,1,2,3,4] [layers...]
        [--mass-scaling 16]

Mass scaling 16 by default (density x16, dt x4): the lab test is quasi-static and so is this one (pick
speed 0.5 m/s against a P-wave speed of ~260 m/s after scaling); the kinetic fraction of the work is
recorded per run, and a run with --mass-scaling 1 (files *_ms1.json) checks that fmax does not move.
    .venv/bin/python benchmarks/dem_indent_layers.py coarse summary [--mass-scaling 1]
With --mass-scaling 1 (the density of the study's own runs, as `rockcut run` and the report make them) the
summary is benchmarks/results/dem_indent_layers_<fidelity>_ms1.json.
"""
import json
import sys
from dataclasses import replace
import time
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
import demcut
from compare.case import load_study
from compare.runner import build_inputs
from compare.metrics import summarize_indentation, indentation_fmax

TABLE4 = {"bU": 2.22, "b": 1.47, "bD": 1.85, "a": 1.86, "aD": 2.23}


def table4_ci():
    """Lab mean and 95 % CI per layer from the specimens in indentation.csv."""
    import csv
    with open(HERE.parent / "cases" / "chuanyandong" / "indentation.csv") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = {}
    for L in TABLE4:
        f = np.array([float(r["fmax_kn"]) for r in rows if r["layer"] == L and r["fmax_kn"]])
        half = stats.t.ppf(0.975, len(f) - 1) * f.std(ddof=1) / np.sqrt(len(f)) if len(f) > 1 else float("nan")
        out[L] = (float(f.mean()), float(half), len(f))
    return out


def tag_of(ms):
    return "" if ms == 16.0 else f"_ms{ms:g}"


def summarize(fid, ms=16.0):
    """Per-layer mean and 95 % CI over the finished runs (runs/<layer>_<seed>[_ms<m>].json)."""
    lab = table4_ci()
    out = {}
    tag = tag_of(ms)
    for L in TABLE4:
        runs = [json.loads(f.read_text()) for f in sorted(RUNS(fid).glob(f"{L}_[0-9]{tag}.json"))]
        if not runs:
            continue
        f = np.array([x["fmax_kn"] for x in runs])
        n = len(f)
        half = stats.t.ppf(0.975, n - 1) * f.std(ddof=1) / np.sqrt(n) if n > 1 else float("nan")
        out[L] = {"runs": runs, "n": n, "mean": float(f.mean()), "ci95": float(half), "lab_mean": lab[L][0],
                  "lab_ci95": lab[L][1], "lab_n": lab[L][2]}
        print(f"{L}: DEM fmax {f.mean():.2f} +- {half:.2f} kN (n={n}, chipped {sum(x['chip_at_mm'] == x['chip_at_mm'] for x in runs)})"
              f"  lab {lab[L][0]:.2f} +- {lab[L][1]:.2f} (n={lab[L][2]})", flush=True)
    (HERE / "results" / f"dem_indent_layers_{fid}{tag}.json").write_text(json.dumps(out, indent=1))


def RUNS(fid):
    d = HERE / "results" / f"dem_indent_{fid}"
    d.mkdir(parents=True, exist_ok=True)
    return d


def main():
    ms = 16.0
    if "--mass-scaling" in sys.argv:
        i = sys.argv.index("--mass-scaling")
        ms = float(sys.argv[i + 1])
        del sys.argv[i:i + 2]
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    if len(sys.argv) > 2 and sys.argv[2] == "summary":
        return summarize(fid, ms)
    seeds = [int(x) for x in sys.argv[2].split(",")] if len(sys.argv) > 2 else list(range(5))
    layers = sys.argv[3:] or list(TABLE4)
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    cal = json.loads((HERE / "results" / f"dem_calibration_{fid}.json").read_text())
    for L in layers:
        mat = demcut.Material(**cal[L]["material"])
        for seed in seeds:
            pick, setup, cfg = build_inputs(study, demcut, "indentation", fid, None, seed)
            setup = replace(setup, mass_scaling=ms)
            t = time.time()
            r = demcut.run_indentation(mat, pick, setup)
            m = summarize_indentation(r, cfg["drop_fraction"])
            run = {"layer": L, "seed": seed, "fmax_kn": m["fmax_kn"], "chipped_force_drop": m["chipped"],
                   "chip_at_mm": (r.info["chip_at"] * 1e3) if r.info["chip_at"] is not None else float("nan"),
                   "chip_volume_cm3": (r.info["chip_volume"] or 0.0) * 1e6,
                   "depth_at_fmax_mm": m["depth_at_fmax_mm"], "end_depth_mm": float(r.displacement[-1] * 1e3),
                   "n": r.n_bodies, "steps": r.steps, "wall_s": time.time() - t,
                   "energy_error": r.info["energy"]["relative_error"], "kinetic_fraction": r.info["kinetic_fraction"],
                   "demcut_version": demcut.__version__, "calibration": {k: cal[L][k] for k in ("ucs_mpa", "bts_mpa", "e_gpa", "rel_error")}}
            run["mass_scaling"] = ms
            f_drop = indentation_fmax(r.force_cutting, cfg["drop_fraction"])
            run["fmax_first_drop_kn"] = f_drop[0] / 1e3
            run["depth_first_drop_mm"] = float(r.displacement[f_drop[1]] * 1e3)
            run["history"] = {"displacement_mm": (r.displacement * 1e3).tolist(), "fc_kn": (r.force_cutting / 1e3).tolist(),
                              "volume_cm3": (r.cut_volume * 1e6).tolist()}
            tag = tag_of(ms)
            (RUNS(fid) / f"{L}_{seed}{tag}.json").write_text(json.dumps(run, indent=1))
            print(f"{L} seed {seed}: fmax {m['fmax_kn']:.3f} kN at {m['depth_at_fmax_mm']:.2f} mm (first 30 % drop: "
                  f"{run['fmax_first_drop_kn']:.3f} kN at {run['depth_first_drop_mm']:.2f} mm), chip at "
                  f"{run['chip_at_mm']:.2f} mm ({run['chip_volume_cm3']:.3f} cm3), force drop {m['chipped']}, "
                  f"{r.n_bodies} particles, {r.steps} steps, {time.time() - t:.0f} s", flush=True)
    summarize(fid, ms)


if __name__ == "__main__":
    main()
