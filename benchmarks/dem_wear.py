"""Indentation F-max (largest force before the first chip) against the pick's tip radius (the wear
mechanism), layer b at coarse fidelity, the study's set-up with mass scaling 16 (the same motion as a
real-density indentation at 4 x 0.5 = 2 m/s, demcut/README.md), over seeds. The calibration is compare's (the
one cache: made once if missing).

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_wear.py [seeds, e.g. 0-4 or 0,1,2]

Prints each run, the seed means, and the least-squares slope of F-max on the tip radius with its 95 %
confidence interval (statsmodels OLS over all runs); writes benchmarks/results/dem_wear.json.
"""
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
import statsmodels.api as sm

from compare.case import load_study
from compare.runner import calibration, write_json
from demcut import IndentationSetup, Pick, Wear, run_indentation

HERE = Path(__file__).resolve().parent
RADII_MM = (0.5, 1.0, 2.0)


def seeds_from(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def fmax_to_first_chip(res):
    chip = res.info["chip_at"]
    k = len(res.force_cutting) if chip is None else int(np.searchsorted(res.displacement, chip)) + 1
    return float(res.force_cutting[:k].max()), chip


def main():
    seeds = seeds_from(sys.argv[1] if len(sys.argv) > 1 else "0-4")
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    _, material = calibration(study, "b", "dem", "coarse", log=lambda *a: None)
    setup = IndentationSetup(resolution=1e-3, mass_scaling=16.0)
    runs = []
    for s in seeds:
        for r in RADII_MM:
            t0 = time.monotonic()
            res = run_indentation(material, Pick(), dataclasses.replace(setup, seed=s), mechanisms=(Wear(r * 1e-3),))
            f, chip = fmax_to_first_chip(res)
            runs.append({"seed": s, "tip_radius_mm": r, "fmax_kn": f / 1e3,
                         "chip_at_mm": None if chip is None else chip * 1e3, "steps": res.steps,
                         "wall_s": time.monotonic() - t0})
            print(f"seed {s} tip {r:.1f} mm: F-max {f / 1e3:.3f} kN, chip at "
                  f"{'none' if chip is None else format(chip * 1e3, '.2f')} mm, {res.steps} steps, "
                  f"{runs[-1]['wall_s']:.0f} s", flush=True)
    x = np.array([r["tip_radius_mm"] for r in runs])
    y = np.array([r["fmax_kn"] for r in runs])
    fit = sm.OLS(y, sm.add_constant(x)).fit()
    lo, hi = fit.conf_int(0.05)[1]
    means = {r: float(y[x == r].mean()) for r in RADII_MM}
    sds = {r: float(y[x == r].std(ddof=1)) if (x == r).sum() > 1 else None for r in RADII_MM}
    summary = {"seeds": seeds, "mean_fmax_kn": means, "sd_fmax_kn": sds, "slope_kn_per_mm": float(fit.params[1]),
               "slope_ci95": [float(lo), float(hi)], "slope_p": float(fit.pvalues[1]), "runs": runs}
    print("seed-mean F-max: " + ", ".join(f"{r} mm {means[r]:.3f} kN (sd {sds[r] or float('nan'):.3f})"
                                          for r in RADII_MM))
    print(f"slope {fit.params[1]:.3f} kN/mm, 95 % CI [{lo:.3f}, {hi:.3f}], p {fit.pvalues[1]:.2g}")
    (HERE / "results").mkdir(exist_ok=True)
    write_json(HERE / "results" / "dem_wear.json", summary)


if __name__ == "__main__":
    main()
