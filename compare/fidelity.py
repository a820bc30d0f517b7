"""Baseline fidelity: each solver's indentation F-max against Table 4, and the two solvers' linear cuts against
each other. The checks the fidelity tests hold the solvers to (tests/test_fidelity_slow.py at coarse, a
smoke-size version in CI), and what a user runs to see how far a model is from the lab.

Table 4's 95 % CI is the confidence interval of the mean of the measured specimens; a solver's F-max is the
mean over its seeds (a seed is a specimen: another packing or mesh jitter), so the two means are compared.
"""
from __future__ import annotations

import math
from pathlib import Path

from .runner import run_test
from .stats import describe


def indentation_against_table4(study, method, fidelity, out_dir, layers=None, seeds=(0,), log=print):
    """{layer: {sim_kn, sim_ci95_kn, seeds, runs_kn, chipped, lab_kn, lab_ci95_kn, rel, inside}} over `layers`
    (default all); `chipped` says, run by run, whether a chip came off (if not, its F-max is the curve's maximum)."""
    out = {}
    for layer in layers or list(study.layers):
        fmax, chipped = [], []
        for seed in seeds:
            s = run_test(study, layer, method, "indentation", fidelity, Path(out_dir) / method / layer / f"s{seed}",
                         seed=seed, log=log)
            fmax.append(s["fmax_kn"])
            chipped.append(bool(s.get("chipped", True)))
        sim = describe(fmax)
        lab = describe([sp.fmax_kn for sp in study.specimens_of(layer)])
        out[layer] = {"sim_kn": sim.mean, "sim_ci95_kn": list(sim.ci95), "seeds": list(seeds), "runs_kn": fmax,
                      "chipped": chipped,
                      "lab_kn": lab.mean, "lab_ci95_kn": list(lab.ci95), "rel": sim.mean / lab.mean - 1.0,
                      "inside": bool(lab.ci95[0] <= sim.mean <= lab.ci95[1])}
    return out


def linear_cuts_against_each_other(study, layer, fidelity, out_dir, seed=0, log=print):
    """Both solvers' linear cut of `layer`: F-bar-max, the cut and chip volumes, and their ratios fem / dem."""
    runs = {m: run_test(study, layer, m, "linear_cut", fidelity, Path(out_dir) / m / "linear_cut", seed=seed, log=log)
            for m in ("dem", "fem")}
    ratio = {k: (runs["fem"][k] / runs["dem"][k] if runs["dem"].get(k) else math.nan)
             for k in ("fmax_kn", "volume_cm3")}
    return {"runs": {m: {k: r.get(k) for k in ("fmax_kn", "fmean_kn", "volume_cm3", "chip_volume_cm3", "travel_mm")}
                     for m, r in runs.items()},
            "fem_over_dem": ratio}


def format_table4(check, method):
    lines = [f"{method}: indentation F-max against Table 4 (mean over seeds / the lab's mean and 95 % CI)"]
    for layer, c in check.items():
        lines.append(f"  {layer:>3}: {c['sim_kn']:.2f} kN vs {c['lab_kn']:.2f} [{c['lab_ci95_kn'][0]:.2f}, "
                     f"{c['lab_ci95_kn'][1]:.2f}] ({c['rel']:+.0%}, {'inside' if c['inside'] else 'OUTSIDE'})")
    return "\n".join(lines)
