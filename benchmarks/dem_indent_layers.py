"""Indentation of the five layers against Table 4 (mean and 95 % CI of five specimens): one calibrated
material per layer (benchmarks/results/dem_calibration_<fidelity>.json, made by
dem_calibrate_layers.py, seed 0: the material), five packings (seeds 0-4: the specimens), the study's
set-up and compare's metrics (build_inputs, summarize_indentation). Writes
benchmarks/results/dem_indent_layers_<fidelity>.json (merged, so layers can run in parallel processes).

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_indent_layers.py [coarse] [nseeds] [layers...]
"""
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
import demcut                                             # noqa: E402
from compare.case import load_study                       # noqa: E402
from compare.runner import build_inputs                   # noqa: E402
from compare.metrics import summarize_indentation         # noqa: E402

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


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    ns = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    layers = sys.argv[3:] or list(TABLE4)
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    cal = json.loads((HERE / "results" / f"dem_calibration_{fid}.json").read_text())
    lab = table4_ci()
    out_path = HERE / "results" / f"dem_indent_layers_{fid}.json"
    for L in layers:
        mat = demcut.Material(**cal[L]["material"])
        runs = []
        for seed in range(ns):
            pick, setup, cfg = build_inputs(study, demcut, "indentation", fid, None, seed)
            t = time.time()
            r = demcut.run_indentation(mat, pick, setup)
            m = summarize_indentation(r, cfg["drop_fraction"])
            runs.append({"seed": seed, "fmax_kn": m["fmax_kn"], "chipped_force_drop": m["chipped"],
                         "chip_at_mm": (r.info["chip_at"] or float("nan")) * 1e3,
                         "chip_volume_cm3": (r.info["chip_volume"] or 0.0) * 1e6,
                         "depth_at_fmax_mm": m["depth_at_fmax_mm"], "n": r.n_bodies, "steps": r.steps,
                         "wall_s": time.time() - t, "energy_error": r.info["energy"]["relative_error"]})
            print(f"{L} seed {seed}: fmax {m['fmax_kn']:.3f} kN at {m['depth_at_fmax_mm']:.2f} mm, chip "
                  f"{runs[-1]['chip_at_mm']:.2f} mm ({runs[-1]['chip_volume_cm3']:.3f} cm3), drop "
                  f"{m['chipped']}, {r.n_bodies} particles, {time.time() - t:.0f} s", flush=True)
        f = np.array([x["fmax_kn"] for x in runs])
        half = stats.t.ppf(0.975, ns - 1) * f.std(ddof=1) / np.sqrt(ns) if ns > 1 else float("nan")
        out = json.loads(out_path.read_text()) if out_path.exists() else {}
        out[L] = {"runs": runs, "mean": float(f.mean()), "ci95": float(half), "lab_mean": lab[L][0],
                  "lab_ci95": lab[L][1], "lab_n": lab[L][2], "demcut_version": demcut.__version__,
                  "calibration": cal[L]["achieved"]}
        tmp = out_path.with_suffix(".tmp"); tmp.write_text(json.dumps(out, indent=1)); tmp.replace(out_path)
        print(f"{L}: DEM fmax {f.mean():.2f} +- {half:.2f} kN (n={ns})  lab {lab[L][0]:.2f} +- {lab[L][1]:.2f} "
              f"(n={lab[L][2]})", flush=True)


if __name__ == "__main__":
    main()
